"""``granheat mpr fit | calibrate | calibrate-detector | lockin | sensitivity | fit-campaign``.

Thin commands over :mod:`granheat.mpr.fit`, :mod:`~granheat.mpr.calibration`,
:mod:`~granheat.mpr.lockin`, :mod:`~granheat.mpr.sensitivity` and
:mod:`~granheat.mpr.campaign`; registered on the ``granheat mpr`` app in
:mod:`granheat.cli.mpr`. Errors are :class:`~granheat.errors.GranheatError` (one line, exit
2); a fit that did not converge exits 1 after writing its result.
"""

import dataclasses
import json
import logging
import math
import os
import sys
from pathlib import Path
from typing import Annotated

import typer

from granheat.bounds import argument
from granheat.errors import ConfigError
from granheat.outputs import transaction
from granheat.units import bare_number

log = logging.getLogger(__name__)


def _pairs(text: str | None, where: str, unit_of=None) -> dict:
    """Parse ``name=value,name=value`` (values numbers or strings with units)."""

    out = {}
    if not text:
        return out
    for item in text.split(","):
        if "=" not in item:
            raise ConfigError(f"{where}: expected name=value, got {item!r}")
        name, value = (s.strip() for s in item.split("=", 1))
        if unit_of is not None:
            out[name] = argument(value, unit_of(name), f"{where} {name}")
        else:  # a bare number is SI
            out[name] = value if bare_number(value) is None else bare_number(value)
    return out


COLUMNS_HELP = ("Column map, e.g. 'frequency=Freq (Hz),amplitude=R [uV],phase=Theta' "
                "(quantities: frequency, amplitude, amplitude_std, phase, phase_std, x, y).")
DETECTOR_HELP = ("JSON from calibrate-detector: amplitudes in volts (V rms) become "
                 "|theta_s| in K.")


def _hashes(*paths) -> dict:
    """{file: SHA-256} of the input files that exist (the sweep's sidecar may not)."""
    from granheat.inputs import sha256

    return {str(p): sha256(p) for p in paths if p is not None and Path(p).is_file()}


def _detector(path: str | None):
    from granheat.mpr.calibration import DetectorCalibration

    return None if path is None else DetectorCalibration.read_json(path)


def _names(text: str) -> tuple[str, ...]:
    names = tuple(s.strip() for s in text.split(",") if s.strip())
    if not names:
        raise ConfigError("--fit: give at least one parameter")
    return names


def _si_unit(name: str) -> str:
    from granheat.mpr.fit import si_unit

    return si_unit(name)


#: the variables by which a user chooses OpenBLAS's threads (OpenBLAS reads the first set)
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def _one_blas_thread_at_load() -> None:
    """Let OpenBLAS start with one thread in this process, unless the user chose a number.

    A fit's dense algebra is on a Jacobian of some 20 x 2 values, too small for OpenBLAS to
    use its threads; yet each OpenBLAS that loads (numpy's, and scipy's own copy) starts one
    thread per core, which spin while they wait for work: on the 2-core development machine
    0.05-0.13 s of the 0.55-0.63 s of CPU of a whole ``granheat mpr fit`` (the less, the
    busier the other core), and more with more cores. The results are the same to the last
    bit. OpenBLAS reads the variable when it loads, so this acts only before numpy is
    imported: in the command's own process, not in a Python session that has imported numpy
    already."""
    if "numpy" not in sys.modules and not any(os.environ.get(v)
                                              for v in BLAS_THREAD_VARIABLES):
        os.environ["OPENBLAS_NUM_THREADS"] = "1"


def fit_command(
    data: str = typer.Argument(..., help="Sweep file: CSV (frequency_Hz, amplitude_K, ... or "
                                         "'Frequency (Hz)', 'R [uV]'...), LabOne CSV/HDF5, "
                                         "TDMS."),
    case: str = typer.Option(..., "--case", help="Case TOML with every fixed input."),
    columns: str = typer.Option(None, "--columns", help=COLUMNS_HELP),
    detector_calibration: str = typer.Option(None, "--detector-calibration",
                                              help=DETECTOR_HELP),
    fit: str = typer.Option("k_eff,d_air", "--fit",
                            help="Parameters to fit: aliases or dotted case paths."),
    out: str = typer.Option(None, "--out", help="Write the result JSON here."),
    plot: str = typer.Option(None, "--plot", help="Write the Fig. 1d/S8-style figure here."),
    phase: bool = typer.Option(False, "--phase", help="Fit amplitude and phase jointly."),
    method: str = typer.Option("least_squares", "--method",
                               help="least_squares (default) or paper (Eq. S8)."),
    covariance: str = typer.Option("auto", "--covariance", help="auto, known or scaled."),
    intervals: str = typer.Option(None, "--intervals", help="profile or bootstrap."),
    budget: str = typer.Option("default", "--budget",
                               help="'default' (assumed inputs, the case's [uncertainty] "
                                    "in their place) or path=u,... (u '2%' or SI number)."),
    no_budget: bool = typer.Option(False, "--no-budget",
                                   help="Skip the uncertainty budget (it costs two refits "
                                        "per input)."),
    initial: str = typer.Option(None, "--initial",
                                help="Start values, e.g. 'k_eff=0.3,d_air=30 um'."),
    keep_replicates: bool = typer.Option(False, "--keep-replicates",
                                         help="Keep replicate rows instead of averaging."),
    unweighted: bool = typer.Option(False, "--unweighted",
                                    help="Ignore the data's sigmas (Eq. S7)."),
    max_nfev: int = typer.Option(None, "--max-nfev", min=1, max=10 ** 6,
                                 help="Most model evaluations (least_squares) or iterations "
                                      "(paper)."),
):
    """Fit case parameters (default k_eff and D_air) to a measured sweep."""
    _one_blas_thread_at_load()
    from granheat.mpr.case import read_case
    from granheat.mpr.fit import fit_sweep
    from granheat.mpr.sweep_data import read_sweep, toml_sidecar_path
    from granheat.outputs import save_figure, sidecar_path

    with transaction(files=[out], figures=[plot]):
        sweep = read_sweep(data, combine="keep" if keep_replicates else "mean",
                           columns=columns,
                           detector_calibration=_detector(detector_calibration))
        model = read_case(case)
        budget_arg = None
        if budget and not no_budget:
            budget_arg = ("default" if budget.strip() == "default"
                          else _pairs(budget, "--budget"))
        result = fit_sweep(sweep, model, _names(fit), initial=_pairs(initial, "--initial",
                                                                     _si_unit),
                           use_phase=phase, method=method, covariance=covariance,
                           weighted=not unweighted, intervals=intervals, budget=budget_arg,
                           options=None if max_nfev is None else
                           {("max_nfev" if method == "least_squares" else "max_iter"): max_nfev})
        result = dataclasses.replace(result, inputs=_hashes(
            data, case, detector_calibration, toml_sidecar_path(data), sidecar_path(data)))
        typer.echo(result.report())
        if out:
            result.write_json(out)
            typer.echo(f"wrote {out}")
        if plot:
            from granheat.mpr.plots import plot_fit

            save_figure(plot_fit(result).figure, plot)
            typer.echo(f"wrote {plot}")
    for w in result.warnings:
        log.warning(w)
    if not result.identifiable:
        typer.echo("granheat: the data cannot identify the fitted parameters (not "
                   "identifiable); fit fewer parameters or measure more frequencies", err=True)
        raise SystemExit(1)  # typer.Exit(1) is swallowed by standalone_mode=False
    if not result.converged:
        typer.echo("granheat: the fit did not converge", err=True)
        raise SystemExit(1)  # typer.Exit(1) is swallowed by standalone_mode=False


def calibrate_command(
    reference_data: str = typer.Argument(..., help="Sweep file measured on the reference."),
    columns: str = typer.Option(None, "--columns", help=COLUMNS_HELP),
    detector_calibration: str = typer.Option(None, "--detector-calibration",
                                              help=DETECTOR_HELP),
    reference: str = typer.Option("borosilicate", "--reference",
                                  help="Reference material name or material TOML."),
    effusivity: str = typer.Option(None, "--effusivity",
                                   help="Override the reference effusivity [W s^0.5/m2/K]."),
    effusivity_std: str = typer.Option(None, "--effusivity-std",
                                       help="Its standard uncertainty (default: file)."),
    method: str = typer.Option("both", "--method", help="slope, full or both."),
    coating_thickness: str = typer.Option("10 um", "--coating-thickness",
                                          help="Pyromark layer on the reference (0: bare)."),
    temperature: str = typer.Option("25 degC", "--temperature",
                                    help="Reference temperature (radiation loss)."),
    beam_width: str = typer.Option("inf", "--beam-width",
                                   help="Laser beam width for the full fit ('inf' = 1D)."),
    fmin: str = typer.Option("0 Hz", "--fmin", help="Use frequencies >= fmin, e.g. '30 mHz'."),
    fmax: str = typer.Option(None, "--fmax", help="Use frequencies <= fmax (default: all)."),
    case: str = typer.Option(None, "--case", help="Case TOML to receive the calibrated q0."),
    write_case: str = typer.Option(None, "--write-case",
                                    help="Write --case with the calibrated q0 here."),
    out: str = typer.Option(None, "--out", help="Write the calibration JSON here."),
):
    """Calibrate the laser heat flux q0 on a coated reference glass (S3)."""
    from granheat.mpr import calibration as cal
    from granheat.mpr.case import case_to_toml, read_case
    from granheat.mpr.sweep_data import read_sweep
    from granheat.outputs import write_text

    if method not in ("slope", "full", "both"):
        raise ConfigError(f"--method: expected slope, full or both, got {method!r}")
    if write_case and not case:
        raise ConfigError("--write-case needs --case (the case that receives q0)")
    e = (None if effusivity is None
         else argument(effusivity, "W*s**0.5/m**2/K", "--effusivity", positive=True))
    u_e_given = (None if effusivity_std is None else
                 argument(effusivity_std, "W*s**0.5/m**2/K", "--effusivity-std",
                          nonnegative=True))
    bw = (math.inf if beam_width.strip() == "inf"
          else argument(beam_width, "m", "--beam-width", positive=True))
    thickness = argument(coating_thickness, "m", "--coating-thickness", nonnegative=True)
    t_ref = argument(temperature, "K", "--temperature", positive=True)
    with transaction(files=[out, write_case]):
        data = read_sweep(reference_data, columns=columns,
                          detector_calibration=_detector(detector_calibration))
        low = argument(fmin, "Hz", "--fmin", nonnegative=True)
        high = math.inf if fmax is None else argument(fmax, "Hz", "--fmax", positive=True)
        data = data.select((data.frequency >= low) & (data.frequency <= high))
        glass, u_e = cal.reference_properties(reference, e, u_e_given)
        results = []
        if method in ("slope", "both"):
            results.append(cal.calibrate_slope(data, glass.effusivity, u_e))
        if method in ("full", "both"):
            ref_case = cal.reference_case(reference, effusivity=e, coating_thickness=thickness,
                                          temperature=t_ref, beam_width=bw)
            results.append(cal.calibrate_full(data, ref_case, u_e))
        typer.echo(cal.calibration_report(results))
        chosen = results[-1]
        typer.echo(f"q0 = {chosen.heat_flux:.2f} +/- {chosen.heat_flux_std:.2f} W/m2 "
                   f"({chosen.method})")
        if out:
            write_text(out, json.dumps({"calibrations": [r.to_dict() for r in results],
                                        "heat_flux": chosen.heat_flux,
                                        "heat_flux_std": chosen.heat_flux_std,
                                        "reference": reference, "data": str(reference_data)},
                                       indent=2) + "\n")
            typer.echo(f"wrote {out}")
        if write_case:
            new = cal.with_heat_flux(read_case(case), chosen.heat_flux,
                                     chosen.heat_flux_std)
            write_text(write_case, case_to_toml(
                new, f"{case} with q0 calibrated ({chosen.method}) on {reference_data}: "
                     f"{chosen.heat_flux:.2f} +/- {chosen.heat_flux_std:.2f} W/m2"))
            typer.echo(f"wrote {write_case}")


def calibrate_detector_command(
    pairs: str = typer.Argument(..., help="CSV: detector_V_rms, pyrometer_K[, "
                                           "pyrometer_std_K]."),
    through_origin: bool = typer.Option(False, "--through-origin",
                                        help="Fit |theta| = g V_rms (no offset)."),
    out: str = typer.Option(None, "--out", help="Write the calibration JSON here."),
):
    """Fit the linear detector map |theta_s| = g V_rms + b to pyrometer readings (Fig. S3b)."""
    from granheat.mpr.calibration import calibrate_detector, read_detector_pairs

    with transaction(files=[out]):
        v, theta, std = read_detector_pairs(pairs)
        cal = calibrate_detector(v, theta, std, through_origin=through_origin,
                                 where=str(pairs))
        typer.echo(cal.report())
        if out:
            cal.write_json(out)
            typer.echo(f"wrote {out}")


def lockin_command(
    records: Annotated[list[Path], typer.Argument(
        help="Raw records CSV (time_s, detector_V[, reference_V]), one per frequency.")],
    out: str = typer.Option(..., "--out", help="Write the sweep CSV here."),
    detector_calibration: str = typer.Option(None, "--detector-calibration",
                                              help="JSON from calibrate-detector: output "
                                                   "in K instead of V_rms."),
    no_drift: bool = typer.Option(False, "--no-drift", help="Fit without the drift term."),
):
    """Digital lock-in of raw detector records into a sweep CSV (amplitude, phase, errors)."""
    import numpy as np

    from granheat.mpr.calibration import DetectorCalibration
    from granheat.mpr.lockin import lockin, read_time_series
    from granheat.mpr.sweep_data import SweepData, write_sweep
    from granheat.outputs import check_file

    check_file(out)
    cal = DetectorCalibration.read_json(detector_calibration) if detector_calibration else None
    rows = []
    for path in records:
        t, v, ref, f = read_time_series(path)
        res = lockin(t, v, ref, f, drift=not no_drift, where=str(path))
        rows.append((res.frequency, res.detector.rms, res.detector.rms_std, res.phase,
                     res.phase_std, res.reference is not None))
        typer.echo(f"{path}: f = {res.frequency:.6g} Hz, V_rms = {res.detector.rms:.6g} "
                   f"+/- {res.detector.rms_std:.2g} V, phase = "
                   f"{math.degrees(res.phase):.3f} +/- {math.degrees(res.phase_std):.3f} deg")
    rows.sort()
    arr = np.array([r[:5] for r in rows])
    amp, amp_std = arr[:, 1], arr[:, 2]
    if cal is not None:
        amp, amp_std = cal.amplitude(amp), cal.amplitude_std(amp, amp_std)
    else:
        log.warning("no --detector-calibration: the sweep holds V_rms ('amplitude (V)'); "
                    "give the calibration to mpr fit")
    has_phase = all(r[5] for r in rows)
    sweep = SweepData(arr[:, 0], amp, amp_std, arr[:, 3] if has_phase else None,
                      arr[:, 4] if has_phase else None, source=str(out))
    write_sweep(out, sweep, volts=cal is None)
    typer.echo(f"wrote {out}")


def sensitivity_command(
    case: str = typer.Argument(None, help="Case TOML (or --from-result)."),
    plot: str = typer.Option(None, "--plot", help="Write the Fig. S9-style figure here."),
    out: str = typer.Option(None, "--out", help="Write the sensitivities CSV here."),
    params: str = typer.Option(None, "--params", help="Parameters (default: all inputs)."),
    scheme: str = typer.Option("central", "--scheme", help="central or forward (paper)."),
    noise: str = typer.Option(None, "--noise",
                              help="Relative amplitude noise for predicted errors (default "
                                   "1 %, or that of --from-result's data)."),
    fit: str = typer.Option("k_eff,d_air", "--fit", help="Parameters of the design."),
    design: int = typer.Option(0, "--design", min=0, max=1000,
                               help="Suggest this many D-optimal frequencies (0: off)."),
    fmin: str = typer.Option("0.03 Hz", "--fmin", help="Design range, lowest frequency."),
    fmax: str = typer.Option("20 Hz", "--fmax", help="Design range, highest frequency."),
    min_ratio: float = typer.Option(1.25, "--min-ratio",
                                    help="Design: each frequency at least this times the "
                                         "one below (1: distinct only)."),
    periods: float = typer.Option(10.0, "--periods",
                                  help="Design: modulation periods measured per frequency "
                                       "(time cost periods/f)."),
    max_time: str = typer.Option(None, "--max-time",
                                 help="Design: longest measurement, e.g. '20 min'."),
    from_result: str = typer.Option(None, "--from-result",
                                    help="result.json of a previous fit: design at its "
                                         "fitted values and noise, for its parameters."),
):
    """Normalised sensitivities (Eq. S9), predicted errors and a D-optimal frequency set."""
    from granheat.mpr.case import read_case
    from granheat.mpr.fit import FitResult, parse_uncertainty
    from granheat.mpr.sensitivity import (
        d_optimal_frequencies,
        design_from_result,
        plot_sensitivity,
        predicted_errors,
        sensitivities,
    )
    from granheat.outputs import csv_text, save_figure, write_text

    if (case is None) == (from_result is None):
        raise ConfigError("give a CASE file or --from-result" +
                          (", not both" if case is not None else ""))
    rel = None if noise is None else parse_uncertainty(noise, 1.0, "--noise")
    if rel is not None and not rel > 0:
        raise ConfigError(f"--noise: expected a relative noise > 0 ('1%' or 0.01), got "
                          f"{noise!r}")
    t_max = None if max_time is None else argument(max_time, "s", "--max-time", positive=True)
    fmin = argument(fmin, "Hz", "--fmin", positive=True)
    fmax = argument(fmax, "Hz", "--fmax", positive=True)
    options = {"min_ratio": min_ratio, "periods": periods, "max_time": t_max}
    with transaction(files=[out], figures=[plot]):
        if from_result:
            previous = FitResult.read_json(from_result)
            model = previous.case
            names = tuple(p.name for p in previous.params)
        else:
            model = read_case(case)
            names = _names(fit)
        sens = sensitivities(model, None if params is None else _names(params),
                             scheme=scheme)
        typer.echo(sens.report())
        if out:
            write_text(out, csv_text(sens.table()))
            typer.echo(f"wrote {out}")
        if plot:
            from matplotlib.figure import Figure

            fig = Figure(figsize=(10, 4))
            axes = fig.subplots(1, 2)
            plot_sensitivity(sens, axes[0])
            plot_sensitivity(sens, axes[1], phase=True)
            save_figure(fig, plot)
            typer.echo(f"wrote {plot}")
    if design and from_result:
        opt = design_from_result(previous, design, fmin, fmax, noise=rel, **options)
        rel = opt["noise"]
        typer.echo("design at the fitted values: " + ", ".join(
            f"{k} = {v:.4g}" for k, v in opt["from_result"].items()))
    else:
        rel = 0.01 if rel is None else rel
        opt = (d_optimal_frequencies(model, design, fmin, fmax, names, noise=rel, **options)
               if design else None)
    pred = predicted_errors(model, model.frequencies, names, noise=rel)
    typer.echo(f"predicted relative standard errors at {100 * rel:.3g} % noise, case sweep: " +
               ", ".join(f"{k} {100 * v:.2f} %" for k, v in pred["relative_stderr"].items()))
    if opt is not None:
        for label in ("log_spaced", "optimal"):
            r = opt[label]
            typer.echo(f"{label:10s}: " + ", ".join(f"{f:.3g}" for f in r["frequencies"]) +
                       " Hz -> " + ", ".join(f"{k} {100 * v:.2f} %"
                                             for k, v in r["relative_stderr"].items()) +
                       f"; {r['time_s'] / 60:.1f} min at {periods:g} periods")


def fit_campaign_command(
    manifest: str = typer.Argument(..., help="Campaign manifest TOML."),
    workers: int = typer.Option(None, "--workers", min=1, max=256,
                                help="Override the number of processes (1 to 256)."),
):
    """Fit every dataset of a campaign; write results.csv, summary.csv and Fig. 2."""
    from dataclasses import replace

    from granheat.mpr.campaign import read_manifest, run_campaign, write_outputs

    camp = read_manifest(manifest)
    if workers is not None:
        if workers < 1:
            raise ConfigError("--workers must be >= 1")
        camp = replace(camp, workers=workers)
    with transaction(folders=[camp.output]):
        outcome = run_campaign(camp)
        paths = write_outputs(camp, outcome)
    for name, path in paths.items():
        typer.echo(f"wrote {name}: {path}")
    for name, msg in outcome["failures"].items():
        typer.echo(f"failed: {name}: {msg}", err=True)
    n_bad = sum(1 for r in outcome["rows"] if not r["converged"])
    if outcome["failures"] or n_bad:
        raise SystemExit(1)  # typer.Exit(1) is swallowed by standalone_mode=False
