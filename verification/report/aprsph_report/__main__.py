"""Command line: python3 -m aprsph_report OUT_DIR writes report.md, report.html, plots/ and recheck.json."""

import argparse
import json
import sys
from pathlib import Path

from . import document, html, markdown
from .figure import write_text
from .load import LoadError, load_report
from .plots import Figures, make_plots
from .recheck import ABSOLUTE_TOLERANCE, RELATIVE_TOLERANCE, describe, disagreements, recheck_report, to_json

EXIT_OK, EXIT_DISAGREE, EXIT_INPUT = 0, 1, 2


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="aprsph_report", description=__doc__)
    parser.add_argument("out_dir", type=Path, help="directory holding report.json from `aprsph verify`")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    parser.add_argument("--tolerance", type=float, default=RELATIVE_TOLERANCE,
                        help=f"relative tolerance of the recheck (default {RELATIVE_TOLERANCE:g})")
    parser.add_argument("--absolute-tolerance", type=float, default=ABSOLUTE_TOLERANCE,
                        help=f"values both below this agree (default {ABSOLUTE_TOLERANCE:g})")
    return parser.parse_args(argv)


def write_outputs(report, rows, figures, args):
    out = report.out_dir
    blocks = document.build(report, rows, figures)
    write_text(out / "report.md", markdown.render(blocks))
    write_text(out / "report.html", html.render(blocks))
    summary = to_json(rows, args.tolerance, args.absolute_tolerance)
    write_text(out / "recheck.json", json.dumps(summary, indent=1) + "\n")


def outcome(rows, out):
    """Exit status and its one-line message."""
    bad = disagreements(rows)
    checked = sum(r.agree is not None for r in rows)
    if bad:
        more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
        return EXIT_DISAGREE, f"aprsph_report: recheck FAILED, {len(bad)} of {checked} disagree: {describe(bad[0])}{more}"
    return EXIT_OK, f"aprsph_report: {checked} rechecks agree; wrote {out / 'report.md'} and {out / 'report.html'}"


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        report = load_report(args.out_dir)
        rows = recheck_report(report, args.tolerance, args.absolute_tolerance)
        figures = Figures() if args.no_plots else make_plots(report, report.out_dir / "plots")
        write_outputs(report, rows, figures, args)
    except LoadError as err:
        print(f"aprsph_report: {err}", file=sys.stderr)
        return EXIT_INPUT
    status, message = outcome(rows, report.out_dir)
    print(message, file=sys.stderr if status else sys.stdout)
    return status


if __name__ == "__main__":
    sys.exit(main())
