"""Benchmark of the MPR forward model (python benchmarks/bench_mpr_forward.py).

Times, on the paper's HSP 40/70 stack at 300 degC with U = 10 mm/s and 20 frequencies
(0.03-20 Hz): the 2D strip sweep at 0.1 % accuracy (rtol 1e-3), the same at 1e-4 and on the
stationary bed, the 1D wide-beam limit, a 3D square spot, and the project's own
finite-volume reference solver on the same case. Each 2D and 3D figure is a ratio to the
previous kernel (H evaluated node by node for each sign of xi, the spot one frequency at a
time; kept below as the baseline), run interleaved in the same process, best of
``--repeat``. CPU time per sweep.
"""

import argparse
import contextlib
import math
import time
from dataclasses import replace

import numpy as np
from performance_tables import Row, Table

import granheat.mpr.forward as forward
from granheat.mpr.forward import sweep
from granheat.mpr.fv_reference import fv_surface_temperature_phasor
from granheat.mpr.impedance import surface_response
from granheat.mpr.presets import paper_case

TARGET_2D = 5e-3  # issue 27: a flowing 20-frequency 2D sweep at rtol 1e-3 [s]


def _baseline_strip(case, omegas, n, breaks):
    """The strip's kernel before the even layers were shared: H at +xi and -xi separately."""
    rules = [(i, sign, ax) for i, pair in enumerate(forward._branches(case, breaks, n))
             for sign, ax in zip((1.0, -1.0), pair, strict=True)]
    xi = np.concatenate([sign * ax.nodes for _, sign, ax in rules])
    om = np.concatenate([np.full(len(ax.nodes), omegas[i]) for i, _, ax in rules])
    h = surface_response(case, om, xi)
    out = np.zeros(len(omegas), complex)
    pos = 0
    for i, _, ax in rules:
        out[i] += np.dot(ax.weights, h[pos:pos + len(ax.nodes)])
        pos += len(ax.nodes)
    return out / (2.0 * math.pi)


def _baseline_spot(case, omegas, n, level):
    """The spot's kernel before: one frequency and one sign of xi at a time."""
    s, d = case.source, case.detector
    breaks = [forward._axis_breaks(s.beam_length, s.shape, 0.0, d.width, (), level,
                                   forward._k_max(case))]
    across = forward._axes(s.beam_length, s.shape, 0.0, d.width, 1.0, breaks, n)[0]
    out = []
    for w in omegas:
        total = 0j
        pair = forward._branches(case, forward._x_breaks(case, [w], level), n)[0]
        for sign, ax in zip((1.0, -1.0), pair, strict=True):
            h = surface_response(case, w, sign * ax.nodes[:, None], across.nodes[None, :])
            total += ax.weights @ h @ across.weights
        out.append(2.0 * total / (4.0 * math.pi**2))
    return np.array(out)


@contextlib.contextmanager
def baseline_kernel():
    """Within the block, :func:`~granheat.mpr.forward.sweep` runs the previous kernel."""
    saved = forward._strip_values, forward._spot_values
    forward._strip_values, forward._spot_values = _baseline_strip, _baseline_spot
    try:
        yield
    finally:
        forward._strip_values, forward._spot_values = saved


def cpu_time(fn, repeat):
    """Mean CPU time [s] of fn(i) over i = 0..repeat-1 after one warm-up call, and the last
    result. Each call gets a slightly different case (fit-like, see :func:`vary`): the
    kernel is evaluated anew every time, while the cached panels and rules are reused."""
    fn(0)
    start = time.process_time()
    for i in range(repeat):
        result = fn(i)
    return (time.process_time() - start) / repeat, result


def vary(case, i):
    """``case`` with k_eff and the air gap D_air changed by 0.1 % i, as a fit changes them."""
    gap = case.layer("air_gap").thickness
    return replace(case.with_layer("air_gap", thickness=gap * (1 + 1e-3 * i)),
                   bed=replace(case.bed, conductivity=case.bed.conductivity * (1 + 1e-3 * i)))


def interleaved(fn, calls, repeat):
    """Best over ``repeat`` alternations of (mean CPU time [s] of ``calls`` calls of fn(i)
    with the present kernel, the same with the baseline kernel), and both last results."""
    ours, base = [], []
    for _ in range(repeat):
        t, r_ours = cpu_time(fn, calls)
        ours.append(t)
        with baseline_kernel():
            t, r_base = cpu_time(fn, calls)
        base.append(t)
    return min(ours), min(base), r_ours, r_base


def tables(repeat: int = 5, fv_frequencies: int = 3) -> list[Table]:
    freqs = np.geomspace(0.03, 20.0, 20)
    case = paper_case("hsp-40-70", 573.15, 0.010)
    still = replace(case, bed=replace(case.bed, velocity=0.0))
    spot = replace(case, source=replace(case.source, beam_length=case.source.beam_width))
    one_d = replace(case, source=replace(case.source, beam_width=math.inf))

    forward._RULES.clear()
    forward._FACTORS.clear()
    forward._axis_breaks.cache_clear()
    start = time.process_time()
    sweep(case, freqs, rtol=1e-3)
    cold = time.process_time() - start
    rows = [Row.now("2D strip, first call (panels and rules built)", f"{cold * 1e3:.2f} ms",
                    "", "", "")]
    worst = 0.0
    for name, c, rtol, calls in (("2D strip, stationary bed, rtol 1e-3", still, 1e-3, 20),
                                 ("2D strip, flowing bed, rtol 1e-3", case, 1e-3, 20),
                                 ("2D strip, flowing bed, rtol 1e-4", case, 1e-4, 20)):
        ours, base, r_ours, r_base = interleaved(
            lambda i, c=c, rtol=rtol: sweep(vary(c, i), freqs, rtol=rtol), calls, repeat)
        worst = max(worst, np.max(np.abs(r_ours.phasor - r_base.phasor) / r_base.amplitude))
        note = (f"target < {TARGET_2D * 1e3:.0f} ms; est. error "
                f"{np.max(r_ours.error / r_ours.amplitude):.1e}" if "flowing bed, rtol 1e-3"
                in name else "")
        rows.append(Row.now(name, f"{ours * 1e3:.2f} ms", f"{base * 1e3:.2f} ms",
                            f"{base / ours:.2f}", note))
    t1, _ = cpu_time(lambda i: sweep(vary(one_d, i), freqs), 200)
    rows.append(Row.now("1D wide beam (closed form)", f"{t1 * 1e3:.3f} ms", "", "", ""))
    ours, base, r_ours, r_base = interleaved(lambda i: sweep(spot, freqs, rtol=1e-3), 1,
                                             max(1, repeat // 3))
    worst = max(worst, np.max(np.abs(r_ours.phasor - r_base.phasor) / r_base.amplitude))
    rows.append(Row.now("3D square spot 20 x 20 mm, rtol 1e-3", f"{ours:.3f} s",
                        f"{base:.3f} s", f"{base / ours:.2f}",
                        f"est. error {np.max(r_ours.error / r_ours.amplitude):.1e}"))
    fv_freqs = np.geomspace(0.03, 20.0, fv_frequencies)
    tfv, fv = cpu_time(lambda i: fv_surface_temperature_phasor(case, fv_freqs), 1)
    tfv20 = tfv * 20 / len(fv_freqs)
    ours = sweep(case, fv_freqs, rtol=1e-6).phasor
    agreement = np.max(np.abs(fv - ours) / np.abs(ours))
    rows.append(Row.now("FV reference solver (its default grid)", f"{tfv20:.2f} s", "", "",
                        f"{len(fv_freqs)} frequencies, scaled to 20; agrees to "
                        f"{agreement:.1e}"))
    rows.append(Row.now("largest relative change of a phasor against the baseline kernel",
                        f"{worst:.1e}", "", "", "round-off"))
    return [Table("mpr_forward", ("model", "time per 20-frequency sweep",
                                  "baseline kernel", "baseline / now", "notes"), tuple(rows))]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="interleaved alternations")
    parser.add_argument("--fv-frequencies", type=int, default=3,
                        help="frequencies the FV reference solves (its time is scaled to 20)")
    args = parser.parse_args(argv)
    for table in tables(args.repeat, args.fv_frequencies):
        print(table.text())


if __name__ == "__main__":
    main()
