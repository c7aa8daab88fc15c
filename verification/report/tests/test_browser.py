"""The browser check of report.html, on planted pages in headless Chromium: a clean page passes, and a
missing image, an anchor no element carries, a link to a missing file, a link leaving the report and a
script error are each reported. The real reports are checked by the ctest `report.browser`."""

import base64

import pytest

from aprsph_report import browser

# A 1x1 PNG, so the clean page has an image that loads.
PIXEL = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg==")


@pytest.fixture(scope="module")
def driver():
    try:
        session = browser.open_browser()
    except browser.BrowserMissing as err:
        pytest.skip(str(err))
    yield session
    session.quit()


def page(tmp_path, body):
    (tmp_path / "plots").mkdir(exist_ok=True)
    (tmp_path / "plots" / "ok.png").write_bytes(PIXEL)
    (tmp_path / "run").mkdir(exist_ok=True)
    (tmp_path / "run" / "result.json").write_text("{}\n")
    path = tmp_path / "report.html"
    path.write_text(f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>t</title></head>'
                    f'<body><h2 id="top">t</h2>{body}</body></html>', encoding="utf-8")
    return path


CLEAN = '<img src="plots/ok.png" alt="ok"><a href="#top">top</a><a href="run/result.json">result</a>'


def test_clean_page_passes_and_is_photographed(driver, tmp_path):
    shot = tmp_path / "shot.png"
    assert browser.check_page(driver, page(tmp_path, CLEAN), shot) == []
    assert shot.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("planted, expected", [
    ('<img src="plots/missing.png" alt="gone">', "image plots/missing.png did not load"),
    ('<a href="#nowhere">x</a>', "link #nowhere: no element has that id"),
    ('<a href="run/missing.json">x</a>', "missing.json does not exist"),
    ('<a href="../elsewhere.html">x</a>', "does not exist"),
    ('<a href="https://example.org/">x</a>', "leads outside the report (https)"),
    ("<script>throw new Error('planted failure')</script>", "planted failure"),
])
def test_each_planted_defect_is_reported(driver, tmp_path, planted, expected):
    problems = browser.check_page(driver, page(tmp_path, CLEAN + planted))
    assert any(expected in p for p in problems), problems


def test_a_link_out_of_the_report_folder_is_refused(driver, tmp_path):
    (tmp_path / "outside.txt").write_text("x")
    inner = tmp_path / "report"
    inner.mkdir()
    problems = browser.check_page(driver, page(inner, CLEAN + '<a href="../outside.txt">x</a>'))
    assert any("outside the report's folder" in p for p in problems), problems


def test_a_missing_image_is_also_a_console_error(driver, tmp_path):
    problems = browser.check_page(driver, page(tmp_path, CLEAN + '<img src="plots/missing.png" alt="gone">'))
    assert any(p.startswith("console:") for p in problems), problems
