"""APR against uniform resolution for the problems whose sinks accrete (the catalogue's applications):
ensembles of runs that differ only in disc.seed (labels STEM_sK) are grouped, each group's metrics given
as mean and scatter, APR's and the base's difference from uniform fine set against the fine runs' own
scatter, the cost beside it (wall time, particle updates, speed-up over fine), and the figures: accreted
mass and rate against time for every run on one plot, the rate's periodogram per group, error against run
time, and face-on Sigma of base, APR and fine side by side."""

import csv
import math
import re
from dataclasses import dataclass, field

import numpy as np
from matplotlib.colors import LogNorm

from .figure import plt
from .figure import save as _save
from .disc import face_on_image
from .load import LoadError, load_snapshot

RATE_FILE = "accretion_rate.csv"
SEED_SUFFIX = re.compile(r"_s\d+$")
# The metrics set side by side when the runs have them; the first present is the headline for the
# error-against-time plot.
COMPARED = ("accreted_total", "mdot_norm", "captured_total", "captured_bound", "accreted_planet", "mdot_planet",
            "ell0", "mdot_ratio", "cavity_radius", "cavity_eccentricity", "gap_depth", "gap_width_hill",
            "torque_gas_norm", "r_trunc", "bound_primary")
# Binary orbits (a = M = G = 1) for the time axis of the rate plots, and the rate's bins per orbit.
ORBIT = 2.0 * math.pi
BINS_PER_ORBIT = 20
# The seed papers' figures (Price & Nealon, SPHERIC; Nealon & Price 2025, abstract), for the table.
PUBLISHED = (
    ("circumbinary disc, APR (3 levels) against 8x particles", "Mdot fractional error 1e-3; speed-up about 2x"),
    ("stellar flyby, APR against uniform high resolution", "speed-up about 6x"),
    ("method paper, all tests", "error in accreted mass < 9%; speed-ups 1.07-6.62x"),
)
ENSEMBLE_HEADERS = ("group", "variant", "runs", "metric", "mean", "scatter (sd)", "difference from fine",
                    "fine scatter / fine mean", "verdict", "difference / its standard error")
COST_HEADERS = ("group", "variant", "runs", "wall s (mean)", "CPU s (mean)", "particle updates (mean)",
                "speed-up over fine (CPU)", "speed-up over fine (wall)")


@dataclass
class Group:
    """Runs of one configuration that differ only in the seed."""

    name: str
    variant: str
    dim: int
    runs: list = field(default_factory=list)

    def values(self, metric):
        return [float(r.metrics[metric]) for r in self.runs if r.status == "ok" and _finite(r.metrics.get(metric))]

    def mean(self, metric):
        v = self.values(metric)
        return float(np.mean(v)) if v else math.nan

    def scatter(self, metric):
        """Sample standard deviation over the seeds (nan for fewer than two)."""
        v = self.values(metric)
        return float(np.std(v, ddof=1)) if len(v) > 1 else math.nan


def _finite(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def rate_path(run):
    path = run.dir / RATE_FILE
    return path if path.is_file() else None


def is_accretion_problem(problem):
    return any(r.status == "ok" and rate_path(r) for r in problem.runs)


def groups_of(problem):
    """The problem's runs grouped by label without its _sK suffix, in the order they first appear."""
    out = {}
    for run in problem.runs:
        name = SEED_SUFFIX.sub("", run.label)
        if name not in out:
            out[name] = Group(name, run.variant, int(run.data.get("dim") or 0))
        out[name].runs.append(run)
    return list(out.values())


def fine_for(group, groups):
    """The uniform-fine group a group is measured against: same dimension, uniform_fine with the group's
    level suffix (_l3) if it has one; None for the fine group itself or when there is none."""
    suffix = "_l3" if group.variant.endswith("_l3") else ""
    if group.variant == "uniform_fine" + suffix:
        return None
    for g in groups:
        if g.dim == group.dim and g.variant == "uniform_fine" + suffix:
            return g
    return None


def compared_metrics(groups):
    return [m for m in COMPARED if any(g.values(m) for g in groups)]


def ensemble_rows(groups):
    """One row per group and metric: mean, scatter, difference from fine against fine's scatter."""
    rows = []
    for metric in compared_metrics(groups):
        for g in groups:
            if not g.values(metric):
                continue
            mean, sd = g.mean(metric), g.scatter(metric)
            fine = fine_for(g, groups)
            diff = spread = z = math.nan
            verdict = "reference" if fine is None and g.variant.startswith("uniform_fine") else "–"
            if fine is not None and fine.values(metric):
                ref = fine.mean(metric)
                if ref != 0.0:
                    diff = (mean - ref) / abs(ref)
                    spread = fine.scatter(metric) / abs(ref)
                    if math.isnan(spread):
                        verdict = "no fine scatter (one fine run)"
                    else:
                        verdict = "within the fine runs' scatter" if abs(diff) <= spread else "beyond the scatter"
                    # Both means' standard errors: the difference of means against its own uncertainty.
                    err = math.sqrt(sd * sd / len(g.values(metric)) + fine.scatter(metric) ** 2 / len(fine.values(metric)))
                    if err > 0.0:
                        z = (mean - ref) / err
            rows.append((g.name, g.variant, str(len(g.values(metric))), metric, _fmt(mean), _fmt(sd),
                         _fmt(diff, signed=True), _fmt(spread), verdict, _fmt(z, 3, signed=True)))
    return rows


def cost_rows(groups):
    """Mean wall and CPU time and particle updates per group, and the speed-up over its fine group in each
    time (CPU time, all threads, is what a shared machine stretches least; runs without it leave it blank)."""
    rows = []
    for g in groups:
        wall, cpu, updates = g.mean("wall_seconds"), g.mean("cpu_seconds"), g.mean("particle_updates")
        fine = fine_for(g, groups)
        speed = {}
        for key, own in (("cpu_seconds", cpu), ("wall_seconds", wall)):
            speed[key] = fine.mean(key) / own if fine is not None and own > 0 else math.nan
        rows.append((g.name, g.variant, str(len(g.runs)), _fmt(wall, 4), _fmt(cpu, 4), _fmt(updates, 4),
                     _fmt(speed["cpu_seconds"], 3), _fmt(speed["wall_seconds"], 3)))
    return rows


def _fmt(value, digits=4, signed=False):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return f"{value:+.{digits}g}" if signed else f"{value:.{digits}g}"


def read_rate(run):
    """(time, total accreted mass) of a run's accretion_rate.csv; LoadError when it is malformed."""
    path = rate_path(run)
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
    except OSError as err:
        raise LoadError(path, f"cannot be read ({err.strerror})") from None
    if not rows or rows[0][0] != "time":
        raise LoadError(path, "not an accretion-rate file (no 'time' header)")
    header = rows[0]
    cols = [i for i, name in enumerate(header) if name.startswith("accreted_")]
    try:
        data = np.array([[float(x) for x in row] for row in rows[1:] if row], dtype=float)
    except ValueError:
        raise LoadError(path, "holds a value that is not a number") from None
    if data.size == 0:
        return np.zeros(0), np.zeros(0)
    if data.ndim != 2 or data.shape[1] != len(header):
        raise LoadError(path, f"rows do not have the header's {len(header)} columns")
    return data[:, 0], data[:, cols].sum(axis=1)


def binned_rate(time, accreted, width):
    """Accretion rate in bins [k w, (k+1) w) from the cumulative accreted mass (rows in time order)."""
    if time.size < 2:
        return np.zeros(0), np.zeros(0)
    # The last row is written at the last step's start, a step short of the end: a bin missing less
    # than 1% of its width still counts (short by at most that step's accretion).
    n = int(math.floor(time[-1] / width + 0.01))
    edges = np.arange(n + 1) * width
    mass = np.interp(edges, time, accreted)
    return edges[:-1] + 0.5 * width, np.diff(mass) / width


def plot_rates(problem, groups, path):
    """Accreted mass and the per-orbit accretion rate against time for every run, coloured by group."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    colours = plt.get_cmap("tab10")
    drawn = 0
    for k, g in enumerate(groups):
        for j, run in enumerate(r for r in g.runs if r.status == "ok" and rate_path(r)):
            t, acc = read_rate(run)
            if t.size < 2:
                continue
            label = f"{g.name} ({g.variant})" if j == 0 else None
            top.plot(t / ORBIT, acc, "-", color=colours(k % 10), lw=1.0, label=label)
            mid, rate = binned_rate(t, acc, ORBIT)
            bottom.step(mid / ORBIT, rate, where="mid", color=colours(k % 10), lw=1.0)
            drawn += 1
    if not drawn:
        plt.close(fig)
        return None
    top.set_ylabel("accreted mass (all sinks)")
    top.set_title(f"{problem.name}: accretion of every run (one line per seed)")
    top.legend(fontsize=7)
    bottom.set_ylabel("accretion rate, per-orbit bins")
    bottom.set_xlabel("time (orbits of 2π)")
    return _save(fig, path)


def plot_periodograms(problem, groups, path):
    """Periodogram of the accretion rate over each run's second half (bins of 1/20 orbit, mean removed,
    as the C++ metric), averaged over each group's seeds; frequencies in units of the orbit's."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = plt.get_cmap("tab10")
    drawn = 0
    for k, g in enumerate(groups):
        spectra = []
        for run in (r for r in g.runs if r.status == "ok" and rate_path(r)):
            t, acc = read_rate(run)
            if t.size < 2:
                continue
            _, rate = binned_rate(t, acc, ORBIT / BINS_PER_ORBIT)
            rate = rate[rate.size // 2:]
            if rate.size < 8:
                continue
            if spectra and rate.size != spectra[0].size:
                continue  # another length is another frequency grid: not averaged with the first
            spectra.append(rate)
        if not spectra:
            continue
        freq = np.fft.rfftfreq(spectra[0].size, d=1.0 / BINS_PER_ORBIT)
        mean = np.mean([np.abs(np.fft.rfft(r - r.mean())) ** 2 * 2.0 / r.size ** 2 for r in spectra], axis=0)
        ax.semilogy(freq[1:], np.maximum(mean[1:], 1e-300), "o-", ms=2.5, color=colours(k % 10),
                    label=f"{g.name} ({len(spectra)} runs)")
        drawn += 1
    if not drawn:
        plt.close(fig)
        return None
    for f, name in ((1.0, "f_B"), (0.2, "lump")):
        ax.axvline(f, color="grey", ls=":", lw=1)
        ax.text(f, ax.get_ylim()[1], name, fontsize=7, va="top")
    ax.set_xlim(0, 4)
    ax.set_xlabel("frequency (orbits⁻¹)")
    ax.set_ylabel("power of the accretion rate")
    ax.set_title(f"{problem.name}: periodogram of the accretion rate, second half of each run", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, path)


def plot_error_time(problem, groups, path):
    """Each run's fractional difference from its fine group's mean in the headline metric against its wall
    time, with the fine runs' own scatter as a band: the Pareto plot of base, APR and fine."""
    metrics = compared_metrics(groups)
    if not metrics:
        return None
    metric = metrics[0]
    ok = [r for g in groups for r in g.runs if r.status == "ok"]
    clock = "cpu_seconds" if ok and all(_finite(r.metrics.get("cpu_seconds")) for r in ok) else "wall_seconds"
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    colours = plt.get_cmap("tab10")
    drawn = 0
    for k, g in enumerate(groups):
        fine = g if g.variant.startswith("uniform_fine") else fine_for(g, groups)
        if fine is None or not fine.values(metric) or fine.mean(metric) == 0.0:
            continue
        ref = fine.mean(metric)
        pts = [(float(r.metrics[clock]), abs(float(r.metrics[metric]) - ref) / abs(ref))
               for r in g.runs if r.status == "ok" and _finite(r.metrics.get(metric))
               and _finite(r.metrics.get(clock))]
        if not pts:
            continue
        ax.plot([p[0] for p in pts], [max(p[1], 1e-6) for p in pts], "o", color=colours(k % 10),
                label=f"{g.name} ({g.variant})")
        drawn += 1
        spread = fine.scatter(metric)
        if g is fine and not math.isnan(spread):
            ax.axhline(spread / abs(ref), color=colours(k % 10), ls="--", lw=1,
                       label=f"{g.name}: scatter of the fine runs")
    if not drawn:
        plt.close(fig)
        return None
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU time, all threads (s)" if clock == "cpu_seconds" else "wall time (s)")
    ax.set_ylabel(f"|{metric} − fine mean| / fine mean (0 drawn at 1e-6)")
    ax.set_title(f"{problem.name}: error against run time ({metric})", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, path)


SIDE_BY_SIDE = ("uniform_base", "apr", "uniform_fine")


def plot_side_by_side(problem, groups, path):
    """Face-on log Sigma of the final snapshots of the first run of base, APR and fine (the lowest dimension
    that has all three), on one extent and one colour scale: the seed paper's figure 2."""
    for dim in sorted({g.dim for g in groups}):
        chosen = []
        for variant in SIDE_BY_SIDE:
            match = [r for g in groups if g.dim == dim and g.variant == variant for r in g.runs
                     if r.status == "ok" and r.final_snapshot]
            if match:
                chosen.append(match[0])
        if len(chosen) == len(SIDE_BY_SIDE):
            break
    else:
        return None
    snaps = [load_snapshot(run.final_snapshot) for run in chosen]
    # One extent for all three: the base run's own (the first), so the panels compare pixel by pixel.
    first = face_on_image(snaps[0])
    half = 0.5 * (first.extent[1] - first.extent[0])
    grids = [(chosen[0], first)] + [(run, face_on_image(snap, half_width=half))
                                    for run, snap in zip(chosen[1:], snaps[1:])]
    top = max(float(np.max(grid.sigma)) for _, grid in grids)
    if not top > 0.0:
        return None
    fig, axes = plt.subplots(1, len(grids), figsize=(5 * len(grids), 4.6))
    for ax, (run, grid) in zip(axes, grids):
        image = ax.imshow(np.ma.masked_less_equal(grid.sigma.T, 0.0), origin="lower", extent=grid.extent,
                          cmap="inferno", norm=LogNorm(vmin=top / 1e4, vmax=top), interpolation="nearest")
        ax.set_facecolor("black")
        ax.set_title(f"{run.label} ({run.variant}), {run.data.get('n_particles')} particles", fontsize=8)
        ax.set_xlabel("x")
    axes[0].set_ylabel("y")
    fig.colorbar(image, ax=list(axes), label="Σ", shrink=0.8)
    return _save(fig, path)


@dataclass
class Tables:
    """The section's tables as rows of formatted cells (document.py makes the blocks)."""

    ensemble: list
    cost: list
    published: tuple = PUBLISHED


def accretion_tables(problem):
    """The ensemble and cost tables of a problem whose sinks accrete, or None."""
    if not is_accretion_problem(problem):
        return None
    groups = groups_of(problem)
    return Tables(ensemble_rows(groups), cost_rows(groups))


def accretion_figures(problem, plot_dir, stem, skipped):
    """(caption, path) pairs of the section's figures; a figure that cannot be drawn is noted in skipped."""
    if not is_accretion_problem(problem):
        return []
    groups = groups_of(problem)
    out = []
    for draw, name, caption in (
            (plot_rates, "rates", "accreted mass and accretion rate against time, every run"),
            (plot_periodograms, "periodogram", "periodogram of the accretion rate, mean over each group's seeds"),
            (plot_error_time, "error_time", "error against run time: each run's difference from the fine mean"),
            (plot_side_by_side, "side_by_side", "face-on Σ of base, APR and fine (final snapshots, one scale)")):
        try:
            path = draw(problem, groups, plot_dir / f"{stem}_{name}.png")
            if path:
                out.append((caption, path))
        except (LoadError, ValueError) as err:
            skipped.append(f"{err} ({caption} not drawn)")
    return out
