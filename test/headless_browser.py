"""Debian's headless Chromium driven by Playwright, for the tests, the benchmark and screenshots
(a test helper: Playwright is a development dependency, not one of the package).

The browser is the system package (``/usr/bin/chromium``, installed by
``scripts/setup.sh``); Playwright (a development dependency) only drives it,
nothing is downloaded. Each session gets a fresh profile directory, and the
flags keep Chromium from contacting anything on its own (updates, sync,
safe-browsing lists), so the only traffic is to the dashboard.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_FLAGS = (
    "--headless=new",
    "--no-sandbox",  # runs as root here (CI too)
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
    "--no-first-run",
    "--no-default-browser-check",
    "--metrics-recording-only",
    "--disable-features=Translate,OptimizationHints,MediaRouter",
)


@contextmanager
def chromium(viewport: tuple[int, int] = (1500, 1000)) -> Iterator[Any]:
    """A Playwright browser context of a fresh headless Chromium; closed on exit."""
    from playwright.sync_api import sync_playwright  # development dependency

    if not CHROMIUM.is_file():
        raise FileNotFoundError(
            f"{CHROMIUM} is missing: run scripts/setup.sh as root (it installs Debian's chromium)"
        )
    profile = tempfile.mkdtemp(prefix="gearbox_dashboard_chromium_")
    try:
        with sync_playwright() as p:
            context = p.chromium.launch_persistent_context(
                profile,
                executable_path=str(CHROMIUM),
                headless=True,
                args=list(CHROMIUM_FLAGS),
                viewport={"width": viewport[0], "height": viewport[1]},
            )
            try:
                yield context
            finally:
                context.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)
