"""Fitting campaigns: many sweeps (material x temperature x velocity x replicate) at once.

A manifest TOML lists the datasets and how to fit them::

    [campaign]
    fit = ["k_eff", "d_air"]      # parameters (aliases or dotted paths)
    use_phase = false
    method = "least_squares"      # or "paper"
    workers = 2                   # parallel processes (1 = in this process)
    output = "campaign-out"       # folder for results.csv, summary.csv, fig2.png
    # case = "case.toml"          # base case; else each dataset uses the paper's preset
    [global]                      # optional: parameters shared within groups
    shared = ["d_air"]
    group_by = ["material", "velocity"]
    [[dataset]]
    file = "hsp_300C_10mm_r1.csv" # relative to the manifest
    material = "hsp-40-70"        # each of these overrides the file's metadata
    temperature = "300 degC"
    velocity = "10 mm/s"
    replicate = 1
    # case = "other.toml"         # a case of its own
    # columns = {frequency = "Freq (Hz)", amplitude = "R [uV]"}   # a column map
    # detector_calibration = "det.json"  # for amplitudes in volts (or in [campaign])

The case of each dataset is its own ``case`` file, else the campaign's ``case`` with the bed
velocity set to the dataset's, else ``paper_case(material, temperature, velocity)`` whose
reported values are the starting point. Results: a tidy table (one row per dataset and
parameter), a summary over replicates (mean, sample standard deviation, count) and the
figure of Fig. 2 (k_eff and D_air vs velocity, one line per temperature, per material).
"""

import math
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from granheat.errors import ConfigError, GranheatError
from granheat.outputs import csv_text, save_figure, sidecar_path, write_text
from granheat.tomlconfig import Table, load_toml

#: the most worker processes a campaign may ask for (manifest or --workers)
MAX_WORKERS = 256


@dataclass(frozen=True)
class DatasetEntry:
    """One dataset of a campaign: the sweep file, its metadata (material, temperature [K],
    velocity [m/s], replicate), an optional case file, and how to read the file: a column
    map ((quantity, column) pairs) and a detector calibration JSON for volts."""

    file: Path
    material: str | None
    temperature: float | None
    velocity: float | None
    replicate: int | None
    case: Path | None
    columns: tuple = ()
    detector_calibration: Path | None = None

    def read(self, combine: str = "mean"):
        """The dataset's sweep (:func:`granheat.mpr.sweep_data.read_sweep`)."""
        from granheat.mpr.calibration import DetectorCalibration
        from granheat.mpr.sweep_data import read_sweep

        cal = (None if self.detector_calibration is None
               else DetectorCalibration.read_json(self.detector_calibration))
        return read_sweep(self.file, combine=combine, columns=dict(self.columns),
                          detector_calibration=cal)


@dataclass(frozen=True)
class Campaign:
    """A parsed manifest: the datasets, fitted parameters, options and the output folder."""

    datasets: tuple
    fit: tuple
    use_phase: bool
    method: str
    workers: int
    output: Path
    case: Path | None
    shared: tuple
    group_by: tuple
    source: str


GROUP_KEYS = ("material", "temperature", "velocity")


def _names(table: Table, key: str, default: list) -> tuple:
    """A list of strings from a manifest table (Table has no reader for string lists)."""
    raw = table._raw(key, default)
    if not isinstance(raw, list) or not all(isinstance(x, str) for x in raw):
        raise ConfigError(f"{table.where(key)}: expected a list of strings")
    return tuple(raw)


def read_manifest(path) -> Campaign:
    """Read a campaign manifest (see the module docstring) strictly.

    Parameters
    ----------
    path : str or path-like
        The manifest (TOML); relative paths in it are relative to its folder.

    Returns
    -------
    Campaign
        The case, the datasets, the fitted parameters and the options.

    Raises
    ------
    ConfigError
        If a key is unknown, missing or invalid, naming the file and key.
    """
    from granheat.mpr.fit import METHODS, unit_of
    from granheat.mpr.sweep_data import parse_columns

    path = Path(path)
    top = Table(load_toml(path), str(path))
    base = path.parent
    c = top.table("campaign", {})
    fit = _names(c, "fit", ["k_eff", "d_air"])
    if not fit:
        raise ConfigError(f"{c.where('fit')}: expected at least one parameter")
    for name in fit:
        try:
            unit_of(name)
        except ConfigError as exc:
            raise ConfigError(f"{c.where('fit')}: {exc}") from None
    use_phase = c.boolean("use_phase", False)
    method = c.choice("method", METHODS, "least_squares")
    workers = c.integer("workers", 1, minimum=1, maximum=MAX_WORKERS)
    output = base / c.string("output", "campaign-out")
    case = c.string("case", None)
    calibration = c.string("detector_calibration", None)
    c.finish()
    g = top.table("global", None)
    shared, group_by = (), ()
    if g is not None:
        shared = _names(g, "shared", [])
        group_by = _names(g, "group_by", ["material", "velocity"])
        for key in group_by:
            if key not in GROUP_KEYS:
                raise ConfigError(f"{g.where('group_by')}: {key!r} is not one of {GROUP_KEYS}")
        for name in shared:
            if name not in fit:
                raise ConfigError(f"{g.where('shared')}: {name!r} is not a fitted parameter")
        g.finish()
    entries = []
    for t in top.tables("dataset"):
        file = base / t.string("file")
        columns = tuple(parse_columns(t.table("columns", {}).data,
                                      t.where("columns")).items())
        own = t.string("detector_calibration", calibration)
        reading = DatasetEntry(file, None, None, None, None, None, columns,
                               None if own is None else base / own)
        meta = reading.read().metadata
        entries.append(replace(
            reading,
            material=t.string("material", meta.material),
            temperature=t.quantity("temperature", "K", meta.temperature, positive=True),
            velocity=t.quantity("velocity", "m/s", meta.velocity),
            replicate=t.integer("replicate", meta.replicate if meta.replicate is not None
                                else 1, minimum=0, maximum=10 ** 6),
            case=(base / t.string("case")) if t.has("case") else None))
        t.finish()
    top.finish()
    if not entries:
        raise ConfigError(f"{path}: no [[dataset]] entries")
    return Campaign(tuple(entries), tuple(fit), use_phase, method, workers, output,
                    (base / case) if case else None, shared, group_by, str(path))


def _relative(path: Path, folder: Path) -> str:
    """``path`` as a manifest in ``folder`` names it: relative where it lies inside, else
    absolute (a study's own sweep files, kept where the user has them)."""
    try:
        return str(path.resolve().relative_to(folder.resolve()))
    except ValueError:
        return str(path.resolve())


def write_manifest(campaign: Campaign, path) -> Path:
    """Write ``campaign`` as a manifest TOML at ``path`` (the layout of the module
    docstring; :func:`read_manifest` reads it back), for the user to run again with
    ``granheat mpr fit-campaign``; returns the path."""
    import os

    import tomli_w

    path = Path(path)
    folder = path.parent
    top = {"fit": list(campaign.fit), "use_phase": campaign.use_phase,
           "method": campaign.method, "workers": campaign.workers,
           "output": os.path.relpath(campaign.output, folder)}
    if campaign.case is not None:
        top["case"] = _relative(campaign.case, folder)
    data = {"campaign": top}
    if campaign.shared or campaign.group_by:
        data["global"] = {"shared": list(campaign.shared), "group_by": list(campaign.group_by)}
    datasets = []
    for e in campaign.datasets:
        entry = {"file": _relative(e.file, folder)}
        entry.update({k: getattr(e, k) for k in ("material", "temperature", "velocity",
                                                  "replicate") if getattr(e, k) is not None})
        if e.case is not None:
            entry["case"] = _relative(e.case, folder)
        if e.columns:
            entry["columns"] = dict(e.columns)
        if e.detector_calibration is not None:
            entry["detector_calibration"] = _relative(e.detector_calibration, folder)
        datasets.append(entry)
    data["dataset"] = datasets
    return write_text(path, tomli_w.dumps(data))


def dataset_case(entry: DatasetEntry, campaign_case: Path | None):
    """The case for one dataset (see the module docstring for the rule)."""
    from granheat.mpr.case import read_case
    from granheat.mpr.presets import paper_case

    if entry.case is not None:
        return read_case(entry.case)
    if campaign_case is not None:
        case = read_case(campaign_case)
        if entry.velocity is not None:
            case = replace(case, bed=replace(case.bed, velocity=entry.velocity))
        return case
    missing = [k for k in ("material", "temperature", "velocity") if getattr(entry, k) is None]
    if missing:
        raise ConfigError(f"{entry.file}: no case given and {', '.join(missing)} unknown "
                          "(needed for the paper's preset): give them in the manifest or in "
                          f"the sweep's metadata ({sidecar_path(entry.file).name}, written "
                          "with it, or its header block)")
    return paper_case(entry.material, entry.temperature, entry.velocity)


def _fit_one(job):
    """Worker: fit one dataset; returns (index, rows, error message or None)."""
    from granheat.mpr.fit import fit_sweep

    index, entry, campaign_case, fit, use_phase, method = job
    try:
        data = entry.read()
        case = dataset_case(entry, campaign_case)
        result = fit_sweep(data, case, fit, use_phase=use_phase, method=method)
    except GranheatError as exc:
        return index, [], str(exc)
    return index, _rows(entry, result, "individual"), None


def _rows(entry: DatasetEntry, result, label: str, names=None) -> list[dict]:
    rows = []
    for i, p in enumerate(result.params):
        if names is not None and p.name not in names:
            continue
        rows.append({
            "file": entry.file.name, "material": entry.material,
            "temperature_K": entry.temperature, "velocity_m_s": entry.velocity,
            "replicate": entry.replicate, "fit": label,
            "parameter": names[p.name] if names is not None else p.name,
            "value": p.value, "stderr": float(result.stderr[i]),
            "ci95_lo": float(result.ci95[i, 0]), "ci95_hi": float(result.ci95[i, 1]),
            "unit": p.unit, "reduced_chi2": result.reduced_chi2,
            "converged": result.converged, "warnings": " | ".join(result.warnings)})
    return rows


def run_campaign(campaign: Campaign, *, progress: bool = True) -> dict:
    """Fit every dataset and, if ``[global]`` is given, the shared-parameter fits.

    Parameters
    ----------
    campaign : Campaign
        The campaign (:func:`read_manifest`); its datasets are fitted in
        ``campaign.workers`` processes.
    progress : bool, optional
        Show a progress bar.

    Returns
    -------
    dict
        {"rows": [one dict per fit], "failures": {file: message}}.
    """
    from granheat.progress import progress as display

    jobs = [(i, e, campaign.case, campaign.fit, campaign.use_phase, campaign.method)
            for i, e in enumerate(campaign.datasets)]
    results: dict[int, list] = {}
    failures = {}
    with display(enabled=progress) as bar:
        task = bar.add_task("fitting", total=len(jobs))

        def record(out):
            index, rows, error = out
            results[index] = rows
            if error is not None:
                failures[campaign.datasets[index].file.name] = error
            bar.advance(task)

        if campaign.workers == 1 or len(jobs) == 1:
            for job in jobs:
                record(_fit_one(job))
        else:
            with ProcessPoolExecutor(max_workers=campaign.workers) as pool:
                futures = [pool.submit(_fit_one, job) for job in jobs]
                for fut in as_completed(futures):
                    record(fut.result())
    rows = [r for i in sorted(results) for r in results[i]]
    if campaign.shared:
        rows.extend(global_fits(campaign, failures))
    return {"rows": rows, "failures": failures}


def _group_key(entry: DatasetEntry, keys) -> tuple:
    return tuple(getattr(entry, k) for k in keys)


def global_fits(campaign: Campaign, failures: dict | None = None) -> list[dict]:
    """Fits in which the ``shared`` parameters are common to all datasets of a group
    (datasets with equal ``group_by`` metadata) and the others are per dataset."""
    from granheat.mpr.fit import _Problem, make_parameters, solve

    failures = {} if failures is None else failures
    groups: dict[tuple, list[int]] = {}
    for i, e in enumerate(campaign.datasets):
        groups.setdefault(_group_key(e, campaign.group_by), []).append(i)
    rows = []
    for key, members in groups.items():
        label = "global:" + ",".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                                     for k, v in zip(campaign.group_by, key, strict=True))
        try:
            cases = [dataset_case(campaign.datasets[i], campaign.case) for i in members]
            data = [campaign.datasets[i].read() for i in members]
            params, names = [], {}
            for name in campaign.fit:
                if name in campaign.shared:
                    p = make_parameters(cases[0], [name])[0]
                    params.append(p)
                    names[p.name] = name
                else:
                    for k, _ in enumerate(members):
                        p = make_parameters(cases[k], [name])[0]
                        p = replace(p, name=f"{name}[{k}]", datasets=(k,))
                        params.append(p)
                        names[p.name] = name
            problem = _Problem(cases, data, tuple(params), campaign.use_phase, 1e-4)
            result = solve(problem, method="least_squares")
        except GranheatError as exc:
            failures[label] = str(exc)
            continue
        for k, i in enumerate(members):
            mine = {pn: n for pn, n in names.items()
                    if pn == n or pn.endswith(f"[{k}]")}
            rows.extend(_rows(campaign.datasets[i], result, label, mine))
    return rows


FIELDS = ("file", "material", "temperature_K", "velocity_m_s", "replicate", "fit",
          "parameter", "value", "stderr", "ci95_lo", "ci95_hi", "unit", "reduced_chi2",
          "converged", "warnings")


def rows_to_csv(rows: list[dict], fields=FIELDS) -> str:
    """The campaign's tidy table as CSV text (columns ``fields``)."""
    return csv_text(rows, fields)


def summarise(rows: list[dict]) -> list[dict]:
    """Mean over replicates for each (fit kind, material, temperature, velocity, parameter)
    of converged individual or global fits, with the sample standard deviation ``std`` of
    the replicates, their count ``n`` and the standard error of the mean three ways:

    * ``stderr_fit`` = sqrt(sum s_i^2)/n from each fit's own standard error s_i;
    * ``stderr_scatter`` = std/sqrt(n) from the replicates' scatter (NaN for n = 1);
    * ``stderr`` = sqrt(max(mean(s_i^2), std^2)/n), the two combined: each replicate's
      variance is its fit variance plus a between-replicate variance
      tau^2 = max(0, std^2 - mean(s_i^2)) (the scatter already holds the fits' own noise,
      so adding the two in quadrature would count it twice). It is the larger of the first
      two, and ``stderr_fit`` for a single replicate.
    """
    groups: dict[tuple, list[tuple[float, float]]] = {}
    for r in rows:
        if not r["converged"]:
            continue
        kind = "individual" if r["fit"] == "individual" else "global"
        key = (kind, r["material"], r["temperature_K"], r["velocity_m_s"], r["parameter"])
        groups.setdefault(key, []).append((r["value"], r["stderr"]))
    out = []
    def order(item):
        kind, mat, t, u, p = item[0]
        return (kind, mat or "", -1.0 if t is None else t, -1.0 if u is None else u, p)

    for (kind, mat, t, u, p), pairs in sorted(groups.items(), key=order):
        v, s = np.array(pairs, float).T
        n = len(v)
        std = float(v.std(ddof=1)) if n > 1 else math.nan
        fit = float(math.sqrt(np.sum(s**2)) / n)
        scatter = std / math.sqrt(n) if n > 1 else math.nan
        out.append({"fit": kind, "material": mat, "temperature_K": t, "velocity_m_s": u,
                    "parameter": p, "mean": float(v.mean()), "std": std, "n": n,
                    "stderr_fit": fit, "stderr_scatter": scatter,
                    "stderr": fit if n == 1 else max(fit, scatter)})
    return out


SUMMARY_FIELDS = ("fit", "material", "temperature_K", "velocity_m_s", "parameter", "mean",
                  "std", "n", "stderr_fit", "stderr_scatter", "stderr")


def plot_campaign(summary: list[dict], fig=None, kind: str = "individual"):
    """Fig. 2: k_eff [W/m/K] (top) and D_air [um] (bottom) vs velocity [mm/s], one line per
    temperature (mean over replicates +- its combined standard error ``stderr`` of
    :func:`summarise`: the fits' own errors and the replicates' scatter), one column per
    material. Returns the figure."""
    from matplotlib.figure import Figure

    from granheat.plotting import span_from_zero

    rows = [r for r in summary if r["fit"] == kind]
    materials = sorted({r["material"] or "" for r in rows})
    params = [p for p in ("k_eff", "d_air") if any(r["parameter"] == p for r in rows)]
    if not params:
        params = sorted({r["parameter"] for r in rows})
    if fig is None:
        fig = Figure(figsize=(4.5 * len(materials), 3.2 * len(params)))
        axes = fig.subplots(len(params), len(materials), squeeze=False)
    else:
        axes = np.array(fig.axes).reshape(len(params), len(materials))
    for col, mat in enumerate(materials):
        for row, par in enumerate(params):
            ax = axes[row, col]
            sel = [r for r in rows if (r["material"] or "") == mat and r["parameter"] == par]
            shown = []  # the velocities drawn [mm/s]
            for t in sorted({r["temperature_K"] for r in sel if r["temperature_K"] is not None}):
                pts = sorted((r for r in sel if r["temperature_K"] == t),
                             key=lambda r: r["velocity_m_s"])
                u = np.array([r["velocity_m_s"] for r in pts]) * 1e3
                shown.extend(u)
                scale = 1e6 if par == "d_air" else 1.0
                m = np.array([r["mean"] for r in pts]) * scale
                s = np.array([r["stderr"] for r in pts]) * scale
                ax.errorbar(u, m, yerr=np.nan_to_num(s), fmt="o-", ms=4, capsize=2,
                            label=f"{t - 273.15:.0f} °C")
            ax.set_xlabel("U [mm/s]")
            span_from_zero(ax, shown)
            ax.set_ylabel(r"$k_{eff}$ [W/m/K]" if par == "k_eff" else
                          r"$D_{air}$ [µm]" if par == "d_air" else par)
            ax.set_title(mat, fontsize=9)
            ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def write_outputs(campaign: Campaign, outcome: dict) -> dict:
    """Write results.csv, summary.csv, failures.txt (if any) and fig2.png into the campaign's
    output folder; returns their paths."""
    out = campaign.output
    paths = {"results": write_text(out / "results.csv", rows_to_csv(outcome["rows"]))}
    summary = summarise(outcome["rows"])
    paths["summary"] = write_text(out / "summary.csv", rows_to_csv(summary, SUMMARY_FIELDS))
    if outcome["failures"]:
        paths["failures"] = write_text(out / "failures.txt", "".join(
            f"{k}: {v}\n" for k, v in outcome["failures"].items()))
    if summary:
        paths["figure"] = save_figure(plot_campaign(summary), out / "fig2.png")
        if any(r["fit"] == "global" for r in summary):
            paths["figure_global"] = save_figure(plot_campaign(summary, kind="global"),
                                                 out / "fig2-global.png")
    return paths
