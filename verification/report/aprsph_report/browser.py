"""Command line: python3 -m aprsph_report.browser REPORT_DIR [REPORT_DIR ...] opens each REPORT_DIR/report.html
in headless Chromium (Debian's chromium and chromium-driver, driven by Selenium) and fails if an image does
not load, a link points at no anchor or file of the report, or the browser's console logs an error. It
saves REPORT_DIR/report_screenshot.png, the top of the page as a reader first sees it."""

import argparse
import os
import shutil
import sys
from pathlib import Path
from urllib.parse import unquote, urlparse

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2
CHROMEDRIVER = "chromedriver"
WINDOW = (1280, 1600)
PAGE_SECONDS = 60

# Every image with whether it loaded (a broken image is complete with no natural width) and every
# link with its attribute and the URL the browser resolved it to.
IMAGES_JS = "return Array.from(document.images, i => [i.getAttribute('src'), i.complete && i.naturalWidth > 0]);"
LINKS_JS = "return Array.from(document.links, a => [a.getAttribute('href'), a.href]);"
IDS_JS = "return Array.from(document.querySelectorAll('[id]'), e => e.id);"


class BrowserMissing(Exception):
    """Chromium or its driver is not installed."""


def open_browser():
    """A headless Chromium session that keeps the console log."""
    driver_path = shutil.which(CHROMEDRIVER)
    if driver_path is None or not (shutil.which("chromium") or shutil.which("chromium-browser")):
        raise BrowserMissing("chromium or chromedriver not found: `bash ci/setup` installs Debian's chromium "
                             "and chromium-driver")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                f"--window-size={WINDOW[0]},{WINDOW[1]}", "--allow-file-access-from-files"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(executable_path=driver_path), options=options)
    driver.set_page_load_timeout(PAGE_SECONDS)
    return driver


def link_problem(attribute, resolved, page, ids):
    """Why a link of the page points nowhere, or None when it reaches an anchor or file of the report."""
    if attribute is None or attribute == "":
        return "a link without a target"
    url = urlparse(resolved)
    if attribute.startswith("#"):
        return None if unquote(url.fragment) in ids else f"link {attribute}: no element has that id"
    if url.scheme != "file":
        return f"link {attribute}: leads outside the report ({url.scheme or 'no scheme'})"
    target = Path(unquote(url.path))
    if not target.exists():
        return f"link {attribute}: {target} does not exist"
    root = page.parent.resolve()
    if root not in target.resolve().parents and target.resolve() != root:
        return f"link {attribute}: {target} is outside the report's folder"
    if url.fragment and target.resolve() == page.resolve() and unquote(url.fragment) not in ids:
        return f"link {attribute}: no element has that id"
    return None


def check_page(driver, page, screenshot=None):
    """Every problem the browser sees on one page (an empty list when there is none)."""
    page = Path(page).resolve()
    driver.get_log("browser")  # drop what an earlier page left
    driver.get(page.as_uri())
    problems = [f"image {src} did not load" for src, loaded in driver.execute_script(IMAGES_JS) if not loaded]
    ids = set(driver.execute_script(IDS_JS))
    problems += [p for p in (link_problem(a, r, page, ids) for a, r in driver.execute_script(LINKS_JS)) if p]
    problems += [f"console: {e.get('message', '').strip()}" for e in driver.get_log("browser")
                 if e.get("level") == "SEVERE"]
    if screenshot is not None:
        partial = Path(screenshot).with_name(Path(screenshot).name + ".partial.png")
        if not driver.save_screenshot(str(partial)):
            problems.append(f"could not save the screenshot {screenshot}")
        else:
            os.replace(partial, screenshot)
    return problems


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="aprsph_report.browser", description=__doc__)
    parser.add_argument("report_dirs", type=Path, nargs="+", help="folders holding report.html")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    pages = [d / "report.html" for d in args.report_dirs]
    for page in pages:
        if not page.is_file():
            print(f"aprsph_report.browser: {page} does not exist (run `aprsph verify` first)", file=sys.stderr)
            return EXIT_INPUT
    try:
        driver = open_browser()
    except BrowserMissing as err:
        print(f"aprsph_report.browser: {err}", file=sys.stderr)
        return EXIT_INPUT
    failed = 0
    try:
        for page in pages:
            problems = check_page(driver, page, page.parent / "report_screenshot.png")
            for p in problems:
                print(f"{page}: {p}", file=sys.stderr)
            failed += bool(problems)
            images = len(driver.execute_script(IMAGES_JS))
            links = len(driver.execute_script(LINKS_JS))
            state = f"{len(problems)} problems" if problems else "ok"
            print(f"{page}: {state} ({images} images, {links} links; screenshot report_screenshot.png)")
    finally:
        driver.quit()
    return EXIT_FAILED if failed else EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
