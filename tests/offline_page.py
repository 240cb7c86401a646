"""Headless Chromium for the browser tests (the plan report, the energy report, the sweep
page): one way to launch it and one way to open a page offline, recording console errors and
every request that would leave the file."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator

import cv2
import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run"]
FIGURES_DRAWN = "document.body.dataset.figures === 'drawn'"

try:
    from playwright.sync_api import sync_playwright
except ImportError:  # pragma: no cover - dev dependency
    sync_playwright = None


def launched() -> Iterator[object]:
    """A Chromium browser for a module's tests; skipped where playwright or Chromium is
    missing, a failure on CI (which installs both)."""
    missing = [what for what, ok in (("playwright", sync_playwright is not None),
                                     ("chromium", os.path.exists(CHROMIUM))) if not ok]
    if missing:
        if os.environ.get("CI"):
            pytest.fail(f"CI must install {', '.join(missing)} (.ci/run, pyproject dev)")
        pytest.skip(f"{', '.join(missing)} not installed")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


class OfflinePage:
    """A page opened offline once ``drawn`` (a JavaScript condition) holds: its console
    errors and the requests it tried (each aborted)."""

    def __init__(self, browser, path, drawn: str = FIGURES_DRAWN):
        self.context = browser.new_context(viewport={"width": 1400, "height": 900},
                                           offline=True)
        self.errors: list[str] = []
        self.requests: list[str] = []

        def route(r) -> None:
            if r.request.url.startswith("file:"):
                r.continue_()
            else:
                self.requests.append(r.request.url)
                r.abort()

        self.context.route("**/*", route)
        self.page = self.context.new_page()
        self.page.on("console", lambda m: self.errors.append(m.text)
                     if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.goto(path.as_uri())
        self.page.wait_for_function(drawn, timeout=90_000)

    def js(self, expr: str, arg: object = None) -> object:
        """``expr`` evaluated in the page (with ``arg`` when it takes one)."""
        return self.page.evaluate(expr, arg)

    def screenshot(self, selector: str, out) -> np.ndarray:
        """The element's screenshot, written to ``out`` and read back as BGR pixels."""
        self.page.locator(selector).screenshot(path=str(out))
        img = cv2.imread(str(out), cv2.IMREAD_COLOR)
        assert img is not None
        return img

    def close(self) -> None:
        """Close the page's context."""
        self.context.close()
