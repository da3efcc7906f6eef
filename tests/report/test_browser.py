"""The HTML report in a real browser: headless Chromium (Debian's ``chromium`` and ``chromium-driver``, driven by
selenium) opens ``report.html`` from a quick ``workbench report``, takes a screenshot, and checks that every image
loaded (naturalWidth > 0), that the page logged no console error and raised no script error, and that the
headline numbers the page shows equal those of ``scores.csv``.

The test skips, saying why, when selenium, Chromium or its driver is missing; ``.ci/run`` installs the browser
and sets ``WORKBENCH_REQUIRE_BROWSER=1``, which turns such a skip into a failure.  The machine has no network: the
browser is started with every background service off, and the page is self-contained.
"""
from __future__ import annotations

import os
import shutil
import struct
from pathlib import Path

import pandas as pd
import pytest

from workbench.notebook_report import HEADLINE_MODELS, HEADLINE_SCORES

CHROMIUM = os.environ.get("WORKBENCH_CHROMIUM", "/usr/bin/chromium")
CHROMEDRIVER = os.environ.get("WORKBENCH_CHROMEDRIVER", "/usr/bin/chromedriver")
FLAGS = ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage", "--window-size=1280,1600"]
# record script errors from the first line of the page on (console errors are read from the browser log too)
ERROR_HOOK = """window.__errors = [];
window.addEventListener('error', e => window.__errors.push(String(e.message || e.type)), true);
window.addEventListener('unhandledrejection', e => window.__errors.push('unhandled rejection: ' + e.reason));"""


def _skip_or_fail(reason: str):
    if os.environ.get("WORKBENCH_REQUIRE_BROWSER") == "1":
        pytest.fail(f"WORKBENCH_REQUIRE_BROWSER=1 but {reason}")
    pytest.skip(reason)


@pytest.fixture
def browser(tmp_path):
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        _skip_or_fail("selenium is not installed (it is in the test extra: pip install -e '.[test]')")
    for path, package in ((CHROMIUM, "chromium"), (CHROMEDRIVER, "chromium-driver")):
        if not (Path(path).is_file() and os.access(path, os.X_OK)):
            _skip_or_fail(f"{path} not found: install Debian's {package} (apt-get install -y chromium "
                          "chromium-driver; .ci/run does it when apt-get is available)")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in FLAGS + [f"--user-data-dir={tmp_path / 'profile'}"]:
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER, log_output=str(tmp_path / "d.log")),
                                  options=opts)
    except Exception as exc:  # noqa: BLE001 - any start failure is reported with its reason
        _skip_or_fail(f"Chromium did not start under chromedriver: {type(exc).__name__}: {str(exc)[:300]}")
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", "the screenshot is not a PNG"
    return struct.unpack(">II", head[16:24])


@pytest.mark.slow
def test_report_in_chromium(browser, quick_report, tmp_path):
    browser.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": ERROR_HOOK})
    browser.get((quick_report / "report.html").resolve().as_uri())
    browser.execute_async_script("""const done = arguments[arguments.length - 1];
        const imgs = Array.from(document.images);
        Promise.all(imgs.map(i => i.complete ? Promise.resolve() :
            new Promise(r => { i.onload = r; i.onerror = r; }))).then(() => done(true));""")
    # screenshot of the whole page
    height = browser.execute_script("return document.documentElement.scrollHeight")
    shot = tmp_path / "report.png"
    browser.set_window_size(1280, min(int(height), 16000))
    assert browser.save_screenshot(str(shot))
    width, h = _png_size(shot)
    assert width >= 1000 and h >= 1000 and shot.stat().st_size > 50_000, "blank or tiny screenshot"
    if os.environ.get("WORKBENCH_SCREENSHOT_DIR"):
        shutil.copy(shot, Path(os.environ["WORKBENCH_SCREENSHOT_DIR"]) / "report.png")
    # every image loaded
    images = browser.execute_script(
        "return Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth, i.naturalHeight])")
    assert len(images) >= 13
    broken = [i for i in images if not (i[1] and i[2] > 0 and i[3] > 0)]
    assert not broken, f"images that did not load: {broken}"
    # no console error, no script error
    errors = [e for e in browser.get_log("browser") if e.get("level") == "SEVERE"]
    assert not errors, errors
    assert browser.execute_script("return window.__errors") == []
    # the banner is visible, the table of contents links resolve
    assert browser.find_element("id", "synthetic-banner").is_displayed()
    missing = browser.execute_script("""return Array.from(document.querySelectorAll('nav.toc a'))
        .map(a => a.getAttribute('href').slice(1)).filter(id => !document.getElementById(id))""")
    assert missing == []
    # headline numbers as the browser renders them = scores.csv
    shown = browser.execute_script("""return Array.from(document.querySelectorAll('table.headline td.score'))
        .map(td => [td.dataset.model, td.dataset.score, td.querySelector('.estimate').innerText,
                    td.querySelector('.ci').innerText])""")
    assert len(shown) == len(HEADLINE_MODELS) * len(HEADLINE_SCORES)
    scores = pd.read_csv(quick_report / "validation" / "scores.csv", comment="#")
    boot = scores[scores["interval"] == "bootstrap percentile"].set_index(["model", "score"])
    for model, score, estimate, ci in shown:
        row = boot.loc[(model, score)]
        assert estimate == f"{row['estimate']:.3f}", (model, score)
        assert ci == f"[{row['ci_low']:.3f}, {row['ci_high']:.3f}]", (model, score)
