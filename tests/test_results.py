"""Every result has one face (granheat.results): to_dict -> from_dict gives equal fields,
write_json -> read_json gives them back from a file, table() is a list of rows; every
compute object raises NotRunError before it has computed."""

import dataclasses
import json
import math

import numpy as np
import pytest

from granheat.conduction import (
    KeffResult,
    ThermalNetwork,
    VoxelConduction,
    bed_properties,
    effective_conductivity,
)
from granheat.conduction.temperature_dependence import TemperatureSweep, keff_vs_temperature
from granheat.conduction.wall_resistance import WallResistance, wall_resistance
from granheat.errors import DataError, NotRunError
from granheat.hx import Rating, Sizing, material_bed, rate, size
from granheat.hx import Sensitivity as HxSensitivity
from granheat.hx.channel import Channel, Design, Flow, NearWall, Wall
from granheat.hx.sensitivity import sensitivity
from granheat.micromechanics import (
    AnalysisOptions,
    ContactCriterion,
    MSDResult,
    ProfileResult,
    RunAnalysis,
    TransverseMSD,
    WallGeometry,
    WallProfiles,
    analyze_run,
)
from granheat.micromechanics.synthetic import lattice_flow
from granheat.mpr import (
    DetectorCalibration,
    FitResult,
    FluxCalibration,
    LockinResult,
    Sensitivity,
    SurfaceProfile,
    Sweep,
    calibrate_detector,
    fit_sweep,
    model_phasor,
    paper_case,
    sensitivities,
    surface_temperature_phasor,
    sweep,
    sweep_from_phasor,
)
from granheat.mpr.calibration import calibrate_slope, reference_case, reference_properties
from granheat.mpr.lockin import lockin
from granheat.testing import fcc, simple_cubic
from granheat.trajectory import write_frames

R = 2e-4


def assert_same(a, b, path="result"):
    """Equal fields, recursively (dataclasses, arrays, NaN equal to NaN)."""
    assert type(a) is type(b), path
    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            if f.compare:
                assert_same(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}")
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            assert_same(a[k], b[k], f"{path}[{k!r}]")
    else:
        np.testing.assert_equal(a, b, err_msg=path)
        if isinstance(a, np.ndarray):
            assert a.dtype == b.dtype, path


def round_trips(result, tmp_path):
    """to_dict -> from_dict and write_json -> read_json give the result's fields again."""
    cls = type(result)
    assert_same(cls.from_dict(result.to_dict()), result)
    path = result.write_json(tmp_path / f"{cls.__name__}.json")
    assert_same(cls.read_json(path), result)
    json.loads(path.read_text())  # Python's json reads it
    rows = result.table()
    assert isinstance(rows, list) and rows and all(isinstance(r, dict) for r in rows)
    return rows


def test_keff_results(tmp_path):
    packing = simple_cubic(3, R)
    walled = simple_cubic(6, R, wall_axis=2)
    resistance = wall_resistance(walled, 573.15, "z", interior=(4 * R, 8 * R))
    assert isinstance(resistance, WallResistance)
    assert len(round_trips(resistance, tmp_path)) == 2
    for model in ("network", "zbs"):
        result = effective_conductivity(packing, 573.15, "y", model)
        assert isinstance(result, KeffResult)
        assert round_trips(result, tmp_path)[0]["k_eff_W_m_K"] == result.value
        assert "k_eff" in result.report()
    sweep = keff_vs_temperature({"a": packing, "b": packing}, [573.15, 923.15], model="zbs",
                                progress=False)
    assert isinstance(sweep, TemperatureSweep)
    rows = round_trips(sweep, tmp_path)
    assert [r["T_degC"] for r in rows] == [300.0, 650.0] and rows[0]["ratio_b_to_a"] == 1.0
    assert sweep.report().split()[:2] == ["T_degC", "k_eff_a_W_m_K"]


def test_fit_and_mpr_results(tmp_path):
    case = paper_case("hsp-40-70", 573.15, 0.010)
    case = dataclasses.replace(case, source=dataclasses.replace(case.source,
                                                                beam_width=math.inf))
    freq = np.geomspace(0.03, 20.0, 10)
    theta = model_phasor(case, freq, 1e-6)
    fit = fit_sweep(sweep_from_phasor(freq, theta, amplitude_std=0.01 * np.abs(theta)), case,
                    rtol=1e-6)
    assert isinstance(fit, FitResult)
    back = FitResult.from_dict(fit.to_dict())
    assert back.to_dict() == fit.to_dict() and back.case == fit.case
    back = FitResult.read_json(fit.write_json(tmp_path / "fit.json"))
    assert back.report() == fit.report()
    assert [r["parameter"] for r in fit.table()] == ["k_eff", "d_air"]
    sens = sensitivities(case, ("k_eff", "d_air"), (0.1, 1.0))
    assert isinstance(sens, Sensitivity)
    assert len(round_trips(sens, tmp_path)) == 2 and np.iscomplexobj(sens.theta)
    t = np.arange(0.0, 50.0, 0.05)
    result = lockin(t, 2 * np.cos(2 * math.pi * 0.1 * t + 0.3), np.cos(2 * math.pi * 0.1 * t),
                    0.1)
    assert isinstance(result, LockinResult)
    round_trips(result, tmp_path)
    assert "lock-in at 0.1 Hz" in result.report()


def test_forward_and_calibration_results(tmp_path):
    case = paper_case("hsp-40-70", 573.15, 0.010)
    forward = sweep(case)
    assert isinstance(forward, Sweep)
    assert len(round_trips(forward, tmp_path)) == len(forward.frequencies)
    assert len(forward.report().splitlines()) == len(forward.frequencies) + 1
    profile = SurfaceProfile(1.0, np.linspace(0.0, 1e-3, 5), np.exp(1j * np.arange(5.0)))
    round_trips(profile, tmp_path)
    detector = calibrate_detector([0.1, 0.2, 0.3, 0.4], [1.0, 2.1, 2.9, 4.0])
    assert isinstance(detector, DetectorCalibration)
    round_trips(detector, tmp_path)
    assert "gain   =" in detector.report()
    glass, u_e = reference_properties()
    bare = reference_case(coating_thickness=0.0, emissivity=0.0, heat_flux=1e4)
    freq = np.geomspace(0.03, 20.0, 6)
    flux = calibrate_slope(sweep_from_phasor(freq, surface_temperature_phasor(bare, freq)),
                           glass.effusivity, u_e)
    assert isinstance(flux, FluxCalibration)
    round_trips(flux, tmp_path)
    assert flux.report().startswith("method")


def test_hx_results(tmp_path):
    design = Design(Channel("plates", 0.006, 0.3, width=0.2), material_bed("hsp-40-70"),
                    NearWall(gap=31e-6), Wall("temperature", temperature=873.15),
                    Flow(0.02, 573.15))
    rating = rate(design, points=21)
    assert isinstance(rating, Rating)
    rows = round_trips(rating, tmp_path)
    assert len(rows) == 21 and math.isinf(rows[0]["h_local_W_m2K"]) is False
    sizing = size(design, outlet_temperature=673.15, points=21)
    assert isinstance(sizing, Sizing)
    round_trips(sizing, tmp_path)
    sens = sensitivity(design, {"no gap": 0.0, "flowing": 31e-6}, k_factors=(1.0,),
                              points=11)
    assert isinstance(sens, HxSensitivity)
    assert math.isinf(sens.cases[0].rating.h_local[0])  # infinity survives the file
    round_trips(sens, tmp_path)


def _frames(n_frames=8):
    p = fcc((3, 6, 3), R, wall_axis=1)
    return p, lattice_flow(p, n_frames, mean=(0.0, 0.0, -0.01), std=(1e-3, 1e-3, 1e-3),
                           angular_std=3.0, dt=2e-4, seed=1, advect=True)


def test_micromechanics_results(tmp_path):
    p, frames = _frames()
    geometry = WallGeometry(1, tuple((w.position, w.normal) for w in p.walls), 2)
    profiles = WallProfiles(geometry, bin_width=R, contacts=None, n_blocks=2).run(frames)
    assert isinstance(profiles.result, ProfileResult)
    rows = round_trips(profiles.result, tmp_path)
    assert set(rows[0]) == set(profiles.result.columns())
    msd = TransverseMSD(geometry, [0.0, 2 * R, 4 * R], max_lag=3).run(frames).result
    assert isinstance(msd, MSDResult)
    round_trips(msd, tmp_path)
    walls = [{"axis": 1, "position": w.position, "normal": w.normal} for w in p.walls]
    h5 = tmp_path / "run" / "frames.h5"
    h5.parent.mkdir()
    write_frames(h5, frames, {"walls": walls, "wall_axis": 1, "flow_axis": 2})
    analysis = analyze_run(h5, AnalysisOptions(contacts=ContactCriterion(gap_tolerance=1e-12),
                                               msd_max_lag=3, n_blocks=2))
    assert isinstance(analysis, RunAnalysis)
    round_trips(analysis, tmp_path)


def test_a_file_that_is_no_result_says_so(tmp_path):
    path = tmp_path / "x.json"
    path.write_text('{"model": "zbs"}')
    with pytest.raises(DataError, match="x.json: not a granheat KeffResult"):
        KeffResult.read_json(path)


@pytest.mark.parametrize("make, call", [
    (lambda: ThermalNetwork(bed_properties(573.15)), "compute(packing, direction)"),
    (lambda: VoxelConduction(1.0, 0.1), "compute(packing, direction)"),
    (lambda: WallProfiles(WallGeometry(1, ((0.0, 1),), 2)), "run(frames)"),
    (lambda: TransverseMSD(WallGeometry(1, ((0.0, 1),), 2), [0.0, 1.0]), "run(frames)"),
])
def test_compute_objects_raise_not_run_before_they_computed(make, call):
    obj = make()
    with pytest.raises(NotRunError, match=rf"{type(obj).__name__}: no result yet; call "
                                          rf"{call.replace('(', '[(]').replace(')', '[)]')}"):
        _ = obj.result
