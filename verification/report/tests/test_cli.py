"""CLI and report-writing tests: outputs exist, hold the check table, and the exit status follows the recheck."""

import json
import subprocess
import re
import sys
from pathlib import Path
from urllib.parse import unquote

import pytest

import synthetic
from aprsph_report.__main__ import main

PACKAGE_DIR = Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """A consistent catalogue with its full report written once (plots are the slow part)."""
    out = synthetic.build_catalogue(tmp_path_factory.mktemp("rendered") / "out")
    return out, main([str(out)])


def test_consistent_catalogue_writes_everything(rendered):
    catalogue, status = rendered
    assert status == 0
    pngs = sorted((catalogue / "plots").glob("*.png"))
    names = {p.name for p in pngs}
    assert {"sound_wave_convergence.png", "sound_wave_cost_rho_l1.png", "blob_cost_rho_l1.png",
            "blob_apr_n24_profile.png", "blob_apr_n24_conservation.png"} <= names
    assert all(p.read_bytes()[:8] == PNG_MAGIC for p in pngs)
    summary = json.loads((catalogue / "recheck.json").read_text())
    assert summary["agree"] is True and summary["n_disagree"] == 0 and summary["n_checked"] == 15


def test_markdown_has_meta_checks_and_recheck(rendered):
    catalogue = rendered[0]
    text = (catalogue / "report.md").read_text()
    assert "| problem | check | metric | run | value | threshold | kind | result | catch margins | why |" in text
    assert "## Catch margins" in text
    assert "| blob | apr_vs_fine | rho_l1 | apr_n24 | 3 | 1.5 | near_baseline | **FAIL** |" in text
    assert "| sound_wave | order_rho_l1 | order | (problem) |" in text
    assert "| commit | abc123 |" in text and "| tier | smoke |" in text
    assert "| C++ | Python | relative difference |" in text
    assert "![error against resolution with fitted order](plots/sound_wave_convergence.png)" in text
    assert "#### Run uniform_fine_n48" in text and "| wall_seconds | 1.2 |" in text


def test_html_has_tables_and_relative_images(rendered):
    catalogue = rendered[0]
    text = (catalogue / "report.html").read_text()
    assert text.startswith("<!DOCTYPE html>") and "<script" not in text
    assert "<th>threshold</th>" in text and '<td class="flag">FAIL</td>' in text
    assert '<img src="plots/blob_apr_n24_profile.png"' in text
    assert "APR within 1.5x of fine &lt;b&gt;" in text
    for src in ("plots/blob_apr_n24_profile.png", "plots/sound_wave_convergence.png"):
        assert (catalogue / src).is_file()


def test_html_links_reach_a_section_or_a_file(rendered):
    """The contents line links each problem's section, each run heading is linked from its problem, and
    every file link names a file of the report's folder (the browser check opens them for real)."""
    catalogue = rendered[0]
    text = (catalogue / "report.html").read_text()
    ids = set(re.findall(r' id="([^"]+)"', text))
    hrefs = re.findall(r'<a href="([^"]+)"', text)
    assert {"#problem-sound_wave", "#problem-blob", "#run-blob-apr_n24"} <= set(hrefs)
    files = [h for h in hrefs if not h.startswith("#")]
    assert "blob/apr_n24/result.json" in files
    assert all(h[1:] in ids for h in hrefs if h.startswith("#"))
    assert all((catalogue / unquote(h)).is_file() for h in files)
    assert "plots/blob_apr_n24_snapshot.png" in text and (catalogue / "plots/blob_apr_n24_snapshot.png").is_file()


def test_no_plots(catalogue, capsys):
    assert main([str(catalogue), "--no-plots"]) == 0
    assert "15 rechecks agree" in capsys.readouterr().out
    assert not (catalogue / "plots").exists()
    assert "<img" not in (catalogue / "report.html").read_text()
    assert "Summary of checks" in (catalogue / "report.md").read_text()


def test_perturbed_metric_fails_with_one_line(catalogue, capsys):
    synthetic.perturb_result(catalogue, "blob/apr_n24", "rho_max", 1.0 + 1e-7)
    assert main([str(catalogue), "--no-plots"]) == 1
    message = capsys.readouterr().err.strip()
    assert "\n" not in message and "recheck FAILED" in message and "blob/apr_n24 rho_max" in message
    assert "DISAGREE" in (catalogue / "report.md").read_text()
    assert json.loads((catalogue / "recheck.json").read_text())["agree"] is False


def test_tolerance_option_loosens_the_check(catalogue):
    synthetic.perturb_result(catalogue, "blob/apr_n24", "rho_max", 1.0 + 1e-7)
    report = json.loads((catalogue / "report.json").read_text())
    run = report["problems"][1]["runs"][2]
    run["metrics"]["rho_max"] *= 1.0 + 1e-7
    (catalogue / "report.json").write_text(json.dumps(report))
    assert main([str(catalogue), "--no-plots", "--tolerance", "1e-6"]) == 0


def test_missing_report_exits_2(tmp_path, capsys):
    assert main([str(tmp_path)]) == 2
    message = capsys.readouterr().err.strip()
    assert "\n" not in message and "report.json: no such file" in message


def test_module_entry_point(catalogue):
    done = subprocess.run([sys.executable, "-m", "aprsph_report", str(catalogue), "--no-plots"], cwd=PACKAGE_DIR,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert (catalogue / "report.html").is_file()
