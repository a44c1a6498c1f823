"""A real headless browser for tests and benchmarks: Debian's chromium, driven by selenium.

    from support.browser import chromium, save_page

    with chromium(tmp_path) as driver:
        driver.get(url)
        save_page(driver, "page.png")

Uses /usr/bin/chromium and /usr/bin/chromedriver (apt packages chromium and chromium-driver;
scripts/bootstrap.sh installs them when run as root), never a browser or driver downloaded at
run time: this machine's network is closed, and the flags keep chromium from reaching out.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage")


def save_page(driver: Any, path: Path | str) -> Path:
    """A PNG of the whole page (the window made as tall as the page first)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    width = driver.get_window_size()["width"]
    chrome = driver.execute_script("return window.outerHeight - window.innerHeight")
    height = driver.execute_script("return document.documentElement.scrollHeight")
    driver.set_window_size(width, height + chrome)
    driver.save_screenshot(str(path))
    return path


@contextmanager
def chromium(profile_dir: Path | None = None, *, width: int = 1500, height: int = 1400) -> Iterator[Any]:
    """A headless chromium with a fresh profile; quit (and its profile removed) on leaving."""
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not Path(p).exists()]
    if missing:
        raise AssertionError(f"{' and '.join(missing)} missing: install Debian's chromium and chromium-driver "
                             "(apt-get install chromium chromium-driver; scripts/bootstrap.sh does it as root)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    own = profile_dir is None
    profile = Path(tempfile.mkdtemp(prefix="playmates-chromium-")) if own else profile_dir
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={profile}")
    options.add_argument(f"--window-size={width},{height}")
    driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=options)
    try:
        yield driver
    finally:
        driver.quit()
        if own:
            shutil.rmtree(profile, ignore_errors=True)
