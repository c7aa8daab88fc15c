"""Build the report's content once as a list of blocks that markdown.py and html.py both render."""

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from .accretion import COST_HEADERS, ENSEMBLE_HEADERS, accretion_tables
from .recheck import disagreements, fit_order

META_KEYS = ("commit", "compiler", "flags", "threads", "machine", "tier", "started", "wall_seconds")
CHECK_HEADERS = ("problem", "check", "metric", "run", "value", "threshold", "kind", "result", "catch margins", "why")
MARGIN_HEADERS = ("problem", "check", "defect", "value under the defect", "threshold", "kind", "catch margin",
                  "verdict")
# A claim is caught by a clear margin at this ratio of the value under the defect to the bound (verify.hpp).
CLEAR_MARGIN = 1.5
RECHECK_HEADERS = ("problem", "run", "metric", "kind", "C++", "Python", "relative difference", "result", "note")
CONVERGENCE_HEADERS = ("name", "metric", "variant", "resolutions", "errors", "order (C++)", "σ (C++)",
                       "order (Python fit)", "σ (Python fit)")
FLAGGED = ("FAIL", "DISAGREE")


@dataclass
class Heading:
    """A section title; level 1 is the page title. With an anchor, links can point at it (#anchor)."""

    level: int
    text: str
    anchor: str = ""


@dataclass
class Links:
    """A line of links: a leading text and (label, href) pairs, href relative to OUT or '#anchor'."""

    text: str
    links: list = field(default_factory=list)


@dataclass
class Para:
    """A paragraph of plain text."""

    text: str


@dataclass
class Table:
    """Column headers and rows of already formatted cells."""

    headers: tuple
    rows: list


@dataclass
class Image:
    """A PNG given by its path relative to OUT."""

    caption: str
    path: str


def anchor(*parts):
    """An HTML id from names: lower case, runs of anything but letters, digits, '_' and '-' as one '-'."""
    return re.sub(r"[^a-z0-9_-]+", "-", "-".join(parts).lower()).strip("-")


# A run's files the report links to, when the run wrote them.
RUN_FILES = ("result.json", "params.toml", "log.txt", "conservation.csv")


def run_links(run, out_dir):
    """Links to the run's own files and its final snapshot, relative to the report's directory."""
    if out_dir is None:
        return None
    paths = [run.dir / name for name in RUN_FILES]
    if run.final_snapshot:
        paths.append(run.final_snapshot)
    links = [(p.name, Path(os.path.relpath(p, out_dir)).as_posix()) for p in paths if p.is_file()]
    return Links("Files:", links) if links else None


def fmt(value, digits=6):
    """A table cell for any JSON value: numbers to `digits` significant figures, missing as a dash."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "–" if math.isnan(value) else f"{value:.{digits}g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(fmt(v, digits) for v in value)
    return str(value)


def verdict(passed):
    return "pass" if passed else "FAIL"


def meta_table(meta):
    keys = list(META_KEYS) + [k for k in meta if k not in META_KEYS]
    return Table(("key", "value"), [(key, fmt(meta.get(key))) for key in keys])


def margin_value(entry):
    """A claim's catch margin as a float ("inf": its run failed under the defect)."""
    value = entry.get("margin")
    return math.inf if value == "inf" or value is None else float(value)


def margin_verdict(entry):
    value = margin_value(entry)
    return "clear" if value >= CLEAR_MARGIN else ("WEAK" if value > 1.0 else "MISSED")


def margins_of(margins, problem, check):
    """'defect: margin' for every defect run that claimed this check."""
    return ", ".join(f"{m['defect']}: {fmt(margin_value(m), 3)}" for m in margins
                     if m.get("problem") == problem and m.get("check") == check)


def check_verdict(check):
    """pass/FAIL; a check on a run kept to show that it fails passes by failing, and says so."""
    if check.get("expected_to_fail"):
        return "pass (fails, as kept to)" if check.get("pass") else "FAIL (kept to fail, but met)"
    return verdict(check.get("pass"))


def check_rows(problems, margins=()):
    """One row per check of each problem given."""
    return [(p.name, fmt(c.get("name")), fmt(c.get("metric")), fmt(c.get("run")) if c.get("run") else "(problem)",
             fmt(c.get("value")), fmt(c.get("threshold")), fmt(c.get("kind")), check_verdict(c),
             margins_of(margins, p.name, c.get("name")) or "–", fmt(c.get("why")))
            for p in problems for c in p.checks]


def margin_table(margins):
    """Every claim of every defect run, weakest first."""
    rows = sorted(margins, key=margin_value)
    return Table(MARGIN_HEADERS, [(fmt(m.get("problem")), fmt(m.get("check")), fmt(m.get("defect")),
                                   fmt(m.get("value")), fmt(m.get("threshold")), fmt(m.get("kind")),
                                   fmt(margin_value(m), 3), margin_verdict(m)) for m in rows])


def margin_blocks(margins):
    """The catch-margin section: how far each claimed defect drives its check beyond the bound."""
    if not margins:
        return [Heading(2, "Catch margins"),
                Para("Not measured in this run: `aprsph verify --margins` reruns the tier under every defect the "
                     "checks claim and lists, for each claim, the value under the defect over the threshold.")]
    weak = [m for m in margins if margin_value(m) < CLEAR_MARGIN]
    text = (f"{len(margins)} claims of {len({m['defect'] for m in margins})} injected defects; "
            f"{len(weak)} below the clear margin {CLEAR_MARGIN} (value under the defect / threshold for upper "
            "bounds, threshold / value for lower bounds, |value - baseline| / (tolerance |baseline|) near a "
            "baseline; inf: the run failed under the defect).")
    return [Heading(2, "Catch margins"), Para(text), margin_table(margins)]


def recheck_result(row):
    return "skipped" if row.agree is None else ("agree" if row.agree else "DISAGREE")


def recheck_rows(rows):
    return [(r.problem, r.run, r.metric, r.kind, fmt(r.cpp, 15), fmt(r.python, 15), fmt(r.rel_diff, 3),
             recheck_result(r), r.note) for r in rows]


def convergence_row(entry):
    try:
        order, sigma = fit_order(entry.get("resolutions", []), entry.get("errors", []))
    except ValueError:
        order, sigma = math.nan, math.nan
    return (fmt(entry.get("name")), fmt(entry.get("metric")), fmt(entry.get("variant")),
            fmt(entry.get("resolutions")), fmt(entry.get("errors"), 4), fmt(entry.get("order"), 4),
            fmt(entry.get("order_sigma"), 3), fmt(order, 4), fmt(sigma, 3))


def run_blocks(run, figures, out_dir=None):
    """Heading, metrics table, links to the run's files and figures of one run."""
    facts = f"variant {run.variant}, resolution {fmt(run.resolution)}, {fmt(run.data.get('n_particles'))} particles"
    blocks = [Heading(4, f"Run {run.label}", anchor("run", run.problem, run.label)),
              Para(f"{facts}; status {run.status}; directory `{run.data.get('dir', run.dir)}`.")]
    links = run_links(run, out_dir)
    if links:
        blocks.append(links)
    if run.data.get("error"):
        blocks.append(Para(f"Error: {run.data['error']}"))
    blocks.append(Table(("metric", "value"), [(k, fmt(v, 8)) for k, v in run.metrics.items()]))
    blocks += [Image(caption, path) for caption, path in figures]
    return blocks


# Headline metrics of a remedy comparison, in column order; a column is shown when any run has it.
REMEDY_METRICS = ("blip_max", "blip_rms", "background_rms", "dipole_inside", "dipole_outside", "v_noise",
                  "reflection", "transmission", "energy_drift", "momentum_drift", "wall_seconds")


def _status(run):
    """A run's status, with its error when it failed (a remedy's failure is a result in itself)."""
    if run.status == "ok":
        return "ok"
    error = (getattr(run, "data", None) or {}).get("error") or ""
    return f"{run.status}: {error}" if error else run.status


def remedy_table(problem):
    """One row per run of a `remedy_*` variant, so the reader sees why the default was chosen; None
    when the problem has no such runs (below the full tier)."""
    runs = [r for r in problem.runs if str(r.variant).startswith("remedy_")]
    if not runs:
        return None
    cols = [k for k in REMEDY_METRICS if any(k in r.metrics for r in runs)]
    rows = [(r.label, _status(r)) + tuple(fmt(r.metrics.get(k), 3) for k in cols) for r in runs]
    return Table(("run", "status") + tuple(cols), rows)


def accretion_blocks(problem):
    """APR against uniform resolution for a problem whose sinks accrete: the seed ensembles' means and
    scatter, the differences from uniform fine against its scatter, the cost, the published figures."""
    tables = accretion_tables(problem)
    if tables is None:
        return []
    blocks = [Heading(3, "APR against uniform resolution"),
              Para("Groups are runs that differ only in disc.seed. A difference from uniform fine within the fine "
                   "runs' own sample scatter is reported as such, not as an error; with one fine run there is no "
                   "scatter to set it against.")]
    if tables.ensemble:
        blocks.append(Table(ENSEMBLE_HEADERS, tables.ensemble))
    blocks += [Table(COST_HEADERS, tables.cost),
               Para("The seed papers' figures beside them (their runs are far longer and larger than these tiers'):"),
               Table(("case", "published"), list(tables.published))]
    return blocks


def problem_blocks(problem, figures, margins=(), out_dir=None):
    """The section of one problem: summary, figures, checks, convergence and runs."""
    blocks = [Heading(2, f"{problem.name} — {verdict(problem.passed)}", anchor("problem", problem.name)),
              Para(problem.summary or "")]
    blocks += [Image(caption, path) for caption, path in figures.problems.get(problem.name, [])]
    blocks += [Heading(3, "Checks"), Table(CHECK_HEADERS, check_rows([problem], margins))]
    if problem.convergence:
        table = Table(CONVERGENCE_HEADERS, [convergence_row(c) for c in problem.convergence])
        blocks += [Heading(3, "Convergence"), table]
    blocks += accretion_blocks(problem)
    remedies = remedy_table(problem)
    if remedies:
        blocks += [Heading(3, "Remedies compared"), remedies]
    blocks.append(Heading(3, "Runs"))
    if problem.runs:
        blocks.append(Links("Runs:", [(r.label, "#" + anchor("run", problem.name, r.label)) for r in problem.runs]))
    for run in problem.runs:
        blocks += run_blocks(run, figures.runs.get((problem.name, run.label), []), out_dir)
    return blocks


def overview(report, rows):
    bad = disagreements(rows)
    checked = sum(r.agree is not None for r in rows)
    n_checks = sum(len(p.checks) for p in report.problems)
    failed = sum(not c.get("pass") for p in report.problems for c in p.checks)
    recheck = f"all {checked} agree" if not bad else f"{len(bad)} of {checked} DISAGREE"
    return Para(f"Catalogue: {verdict(report.passed)} ({n_checks - failed} of {n_checks} checks pass). "
                f"Python recheck: {recheck}.")


def build(report, rows, figures):
    """All blocks of the report, in order."""
    contents = [(f"{p.name} ({verdict(p.passed)})", "#" + anchor("problem", p.name)) for p in report.problems]
    blocks = [Heading(1, "aprsph verification report"), overview(report, rows),
              Links("Problems:", contents),
              Heading(2, "Meta"), meta_table(report.meta),
              Heading(2, "Summary of checks"), Table(CHECK_HEADERS, check_rows(report.problems, report.margins))]
    blocks += margin_blocks(report.margins)
    blocks += [Heading(2, "Recheck: C++ value against Python recomputation"),
               Table(RECHECK_HEADERS, recheck_rows(rows))]
    if figures.skipped:
        blocks += [Heading(2, "Figures not drawn"), Table(("reason",), [(s,) for s in figures.skipped])]
    for problem in report.problems:
        blocks += problem_blocks(problem, figures, report.margins, report.out_dir)
    return blocks
