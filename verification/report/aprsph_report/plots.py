"""Matplotlib (Agg) figures: convergence, error against run time, density across zones, conservation ledgers,
the disc figures of runs with point masses (disc_plots.py) and each other run's final snapshot (render.py)."""

import math
import re
from dataclasses import dataclass, field

import numpy as np

from .accretion import accretion_figures
from .disc_plots import disc_figures
from .figure import plt
from .figure import save as _save
from .load import LoadError, load_apr_ledger, load_conservation, load_snapshot
from .recheck import fit_order
from .render import render

FLOOR = 1e-18
SNAPSHOT_PIXELS = 128  # the report's snapshot pictures: enough to see a zone, cheap for every run
REFERENCE_OFFSET = 0.5  # the fitted-slope line is drawn below the data so both stay visible


@dataclass
class Figures:
    """Written PNGs by problem and by run, as (caption, path relative to OUT) pairs, plus skipped plots."""

    problems: dict = field(default_factory=dict)
    runs: dict = field(default_factory=dict)
    skipped: list = field(default_factory=list)


def safe_name(*parts):
    """A file-name stem built from labels."""
    return "_".join(re.sub(r"[^A-Za-z0-9._-]+", "-", str(part)) for part in parts)


def minimum_image_radius(coords, centre, box_lo, box_hi, periodic):
    """Distance of each particle from centre, wrapping periodic axes to the nearest image."""
    coords = np.atleast_2d(np.asarray(coords, dtype=float))
    dim = coords.shape[1]
    delta = coords - np.asarray(centre, dtype=float)[:dim]
    length = np.asarray(box_hi, dtype=float)[:dim] - np.asarray(box_lo, dtype=float)[:dim]
    wrap = np.asarray(periodic, dtype=bool)[:dim] & (length > 0)
    safe = np.where(wrap, length, 1.0)
    delta = np.where(wrap, delta - safe * np.round(delta / safe), delta)
    return np.sqrt(np.sum(delta * delta, axis=1))


def _positive(values):
    return len(values) > 0 and all(v is not None and v > 0 for v in values)


def plot_convergence(problem, path):
    """Error against resolution for each convergence entry, with its fitted-order reference line."""
    entries = [c for c in problem.convergence if _positive(c.get("errors", [])) and _positive(c.get("resolutions", []))]
    if not entries:
        return None
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for entry in entries:
        _convergence_series(ax, entry)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("resolution")
    ax.set_ylabel("error")
    ax.set_title(f"{problem.name}: convergence")
    ax.legend(fontsize=8)
    return _save(fig, path)


def _convergence_series(ax, entry):
    res = np.asarray(entry["resolutions"], dtype=float)
    err = np.asarray(entry["errors"], dtype=float)
    name = f"{entry.get('name', entry.get('metric'))} ({entry.get('variant', '')})"
    line, = ax.plot(res, err, "o-", label=name)
    order = entry.get("order")
    if order is None:
        try:
            order = fit_order(res, err)[0]
        except ValueError:
            return
    anchor_r, anchor_e = math.exp(np.mean(np.log(res))), math.exp(np.mean(np.log(err)))
    sigma = entry.get("order_sigma")
    text = f"slope -{order:.3g}" + (f" ± {sigma:.2g}" if sigma is not None else "")
    reference = REFERENCE_OFFSET * anchor_e * (res / anchor_r) ** (-order)
    ax.plot(res, reference, "--", color=line.get_color(), alpha=0.7, label=text + " (fitted, offset)")


def cost_metrics(problem):
    """Metrics worth plotting against wall time: convergence metrics, then rechecked ones, then per-run checks."""
    names = [c.get("metric") for c in problem.convergence]
    names += [spec.get("metric") for run in problem.runs for spec in run.rechecks]
    if not names:
        names = [c.get("metric") for c in problem.checks if c.get("run")]
    return [n for i, n in enumerate(names) if n and n != "wall_seconds" and n not in names[:i]]


def plot_cost(problem, metric, path):
    """Metric against wall_seconds, one series per variant, each point labelled with its resolution."""
    series = _cost_series(problem, metric)
    if not series:
        return None
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for variant, points in series.items():
        points.sort()
        ax.plot([p[0] for p in points], [p[1] for p in points], "o-", label=variant)
        for seconds, value, resolution in points:
            ax.annotate(str(resolution), (seconds, value), fontsize=7, xytext=(3, 3), textcoords="offset points")
    values = [p[1] for points in series.values() for p in points]
    ax.set_xscale("log")
    ax.set_yscale("log" if _positive(values) else "linear")
    ax.set_xlabel("wall seconds")
    ax.set_ylabel(metric)
    ax.set_title(f"{problem.name}: {metric} against run time")
    ax.legend(fontsize=8)
    return _save(fig, path)


def _cost_series(problem, metric):
    series = {}
    for run in problem.runs:
        seconds, value = run.metrics.get("wall_seconds"), run.metrics.get(metric)
        if run.status == "ok" and _is_number(seconds) and seconds > 0 and _is_number(value):
            series.setdefault(run.variant, []).append((seconds, value, run.resolution))
    return series


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def profile_values(snap):
    """(values, axis label) for the density profile: rho/rho_ref - 1 when a reference exists, else rho."""
    rho = np.asarray(snap.get("Density"), dtype=float)
    if "ReferenceDensity" in snap.fields:
        return rho / np.asarray(snap.fields["ReferenceDensity"], dtype=float) - 1.0, "ρ/ρ_ref − 1"
    return rho, "ρ"


def plot_profile(run, snap, path):
    """Density against distance from each zone centre, coloured by refinement level, zone radii marked."""
    keep = np.asarray(snap.fields.get("Fixed", np.zeros(snap.n)), dtype=int) != 1
    values, label = profile_values(snap)
    levels = np.asarray(snap.fields.get("RefinementLevel", np.zeros(snap.n)), dtype=int)
    fig, axes = plt.subplots(1, len(run.zones), figsize=(6 * len(run.zones), 4.5), squeeze=False)
    for ax, zone in zip(axes[0], run.zones):
        radius = minimum_image_radius(snap.fields["Coordinates"], zone["centre"], snap.box_lo, snap.box_hi,
                                      snap.periodic)
        _profile_panel(ax, radius[keep], values[keep], levels[keep], zone)
        ax.set_ylabel(label)
        ax.set_title(f"{run.problem}/{run.label} t={snap.time:.4g}")
    return _save(fig, path)


def _profile_panel(ax, radius, values, levels, zone):
    cmap = plt.get_cmap("viridis")
    top = max(int(levels.max()) if levels.size else 0, 1)
    for level in np.unique(levels):
        pick = levels == level
        ax.plot(radius[pick], values[pick], ".", ms=3, color=cmap(level / top), label=f"level {level}")
    for r in zone.get("radii", []):
        ax.axvline(r, color="grey", ls="--", lw=1)
    centre = ", ".join(f"{c:.3g}" for c in zone["centre"])
    ax.set_xlabel(f"distance from zone centre ({centre})")
    ax.legend(fontsize=8, markerscale=3)


def conservation_series(ledger):
    """Relative changes since the first output: mass, |momentum| over √(2 M E), total energy."""
    mass, etot = ledger["mass"], ledger["etot"]
    momentum = np.stack([ledger[k] - ledger[k][0] for k in ("px", "py", "pz")], axis=1)
    scale = math.sqrt(2.0 * abs(mass[0]) * abs(etot[0])) or 1.0
    return {"mass": (mass - mass[0]) / (abs(mass[0]) or 1.0),
            "|Δp| / √(2 M E₀)": np.sqrt(np.sum(momentum * momentum, axis=1)) / scale,
            "energy": (etot - etot[0]) / (abs(etot[0]) or 1.0)}


def plot_conservation(run, path):
    """Conservation ledger against time and, for APR runs, splits and merges per output."""
    ledger = load_conservation(run.conservation)
    if ledger["time"].size == 0:
        raise LoadError(run.conservation, "no data rows")
    apr = load_apr_ledger(run.apr_ledger) if run.apr_ledger else None
    fig, axes = plt.subplots(1, 2 if apr else 1, figsize=(12 if apr else 6, 4.5), squeeze=False)
    ax = axes[0][0]
    for name, values in conservation_series(ledger).items():
        ax.semilogy(ledger["time"], np.maximum(np.abs(values), FLOOR), "o-", ms=3, label=name)
    ax.set_xlabel("time")
    ax.set_ylabel("|relative change| since t0")
    ax.set_title(f"{run.problem}/{run.label}: conservation")
    ax.legend(fontsize=8)
    if apr:
        _ledger_panel(axes[0][1], apr, run)
    return _save(fig, path)


def _ledger_panel(ax, apr, run):
    ax.plot(apr["time"], apr["splits"], "o-", label="splits")
    ax.plot(apr["time"], apr["merges"], "s-", label="merges")
    ax.set_xlabel("time")
    ax.set_ylabel("events per output")
    ax.set_title(f"{run.problem}/{run.label}: APR ledger")
    ax.legend(fontsize=8)


def make_plots(report, plot_dir):
    """Write every figure of the catalogue into plot_dir; unreadable inputs are listed as skipped."""
    figures = Figures()
    for problem in report.problems:
        figures.problems[problem.name] = _problem_figures(report, problem, plot_dir, figures.skipped)
        for run in problem.runs:
            figures.runs[(problem.name, run.label)] = _run_figures(report, run, plot_dir, figures.skipped)
    return figures


def _relative(report, path):
    return path.relative_to(report.out_dir).as_posix()


def _problem_figures(report, problem, plot_dir, skipped):
    out = [(caption, _relative(report, path))
           for caption, path in accretion_figures(problem, plot_dir, safe_name(problem.name, "accretion"), skipped)]
    path = plot_convergence(problem, plot_dir / f"{safe_name(problem.name, 'convergence')}.png")
    if path:
        out.append(("error against resolution with fitted order", _relative(report, path)))
    for metric in cost_metrics(problem):
        path = plot_cost(problem, metric, plot_dir / f"{safe_name(problem.name, 'cost', metric)}.png")
        if path:
            out.append((f"{metric} against run time", _relative(report, path)))
    return out


def _run_figures(report, run, plot_dir, skipped):
    out = []
    if run.status != "ok":
        return out
    stem = safe_name(run.problem, run.label)
    try:
        if run.zones and run.final_snapshot:
            path = plot_profile(run, load_snapshot(run.final_snapshot), plot_dir / f"{stem}_profile.png")
            out.append(("density across refinement zones (final snapshot)", _relative(report, path)))
        if run.conservation:
            path = plot_conservation(run, plot_dir / f"{stem}_conservation.png")
            out.append(("conservation ledger" + (" and APR ledger" if run.apr_ledger else ""),
                        _relative(report, path)))
    except LoadError as err:
        skipped.append(str(err))
    discs = disc_figures(run, plot_dir, stem, skipped)
    out += [(caption, _relative(report, path)) for caption, path in discs]
    if not discs and run.final_snapshot:
        out += _snapshot_picture(report, run, plot_dir / f"{stem}_snapshot.png", skipped)
    return out


def _snapshot_picture(report, run, path, skipped):
    """The final snapshot as `aprsph render` draws it (density; a slice through a 3D run's middle;
    particles by refinement level beside it where APR refined any)."""
    try:
        render(run.final_snapshot, path, pixels=SNAPSHOT_PIXELS)
    except (LoadError, ValueError) as err:
        reason = str(err) if isinstance(err, LoadError) else f"{run.final_snapshot}: {err}"
        if reason not in skipped:  # a snapshot the profile could not read is listed once
            skipped.append(reason)
        return []
    return [("final snapshot, drawn by `aprsph render`", _relative(report, path))]
