"""Looking at Meshcat pages in a real browser: Debian's chromium driven by Playwright.

Playwright is pointed at the system browser and never downloads one. Where chromium or
Playwright is missing the tests skip and say why, except under CI (`CI=true`), where they fail:
CI installs chromium (.ci/run) and must run them.

What is drawn is judged from the screenshot's pixels, by the colours of the models
(sim/models): the arm's orange links, the box's green, the table's brown. An empty Meshcat (its
grid and background) has none of them, which `empty_page_colours` shows in each test.
"""

from __future__ import annotations

import dataclasses
import gc
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 960, "height": 720}
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts" / "sim-page"

# Fewest pixels of each colour for "drawn" at 960x720 with sim.view's camera (measured: arm
# about 1,800-2,600, box 190-290, table 55,000; an empty page at most a few dozen of each).
DRAWN = {"arm": 800, "box": 80, "table": 20_000}
MOVED_PX = 25  # the box's centre moved at least this far on screen


def require_browser() -> None:
    """Skip (fail under CI) unless chromium and Playwright are here."""
    missing = []
    if not CHROMIUM.exists():
        missing.append(f"{CHROMIUM} (Debian: apt-get install -y chromium)")
    if not _playwright_importable():
        missing.append("the playwright package (pip install -e '.[dev]')")
    if not missing:
        return
    reason = "no browser to look at the 3D page with: missing " + "; ".join(missing)
    if os.environ.get("CI") == "true":
        pytest.fail(reason + " (CI must run this test: .ci/run installs chromium)")
    pytest.skip(reason)


def _playwright_importable() -> bool:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return False
    return True


@contextmanager
def browser_page() -> Iterator[object]:
    """A page of a fresh headless chromium (the system's), closed afterwards."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            yield browser.new_page(viewport=VIEWPORT)
        finally:
            browser.close()


@dataclasses.dataclass(frozen=True)
class Colours:
    """Pixel counts (and the centre, x y) of each model colour in one screenshot."""

    counts: dict[str, int]
    centres: dict[str, tuple[float, float] | None]

    def drawn(self) -> list[str]:
        """The parts of the cell that are visibly there."""
        return [part for part, least in DRAWN.items() if self.counts[part] >= least]

    def box_moved_from(self, other: Colours) -> float:
        a, b = self.centres["box"], other.centres["box"]
        assert a is not None and b is not None, "the box is not on both screenshots"
        return float(np.hypot(a[0] - b[0], a[1] - b[1]))


def colours(png: Path) -> Colours:
    from PIL import Image

    rgb = np.asarray(Image.open(png).convert("RGB")).astype(int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    orange = (r > 150) & (r > 1.5 * g) & (g > 1.5 * b)  # arm links: diffuse 1 0.5 0
    masks = {
        "arm": orange,
        "box": (g > 80) & (g > 1.4 * r) & (g > 1.4 * b),  # diffuse 0.15 0.7 0.2
        "table": (r > 90) & (r > 1.15 * g) & (g > 1.2 * b) & ~orange,  # diffuse 0.6 0.45 0.3
    }
    counts, centres = {}, {}
    for part, mask in masks.items():
        ys, xs = np.nonzero(mask)
        counts[part] = int(mask.sum())
        centres[part] = (float(xs.mean()), float(ys.mean())) if len(xs) else None
    return Colours(counts, centres)


def screenshot(page, name: str) -> tuple[Path, Colours]:  # type: ignore[no-untyped-def]
    """Screenshot the page into test-artifacts/sim-page/NAME.png; its colours."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    path = ARTIFACTS / f"{name}.png"
    page.screenshot(path=str(path))
    return path, colours(path)


def open_recording(page, html: Path) -> float:  # type: ignore[no-untyped-def]
    """Load a recording page offline and wait for its animation; the animation's length (s)."""
    page.route("http*://**", lambda route: route.abort())  # offline: nothing may be fetched
    page.goto(html.resolve().as_uri())
    page.wait_for_function("() => window.viewer && viewer.animator.duration > 0", timeout=60_000)
    return float(page.evaluate("() => viewer.animator.duration"))


def seek(page, seconds: float) -> None:  # type: ignore[no-untyped-def]
    """Stop the animation at `seconds` (clamped to its length) and let it render."""
    page.evaluate(f"() => {{ viewer.animator.pause(); viewer.animator.seek({seconds}); }}")
    page.wait_for_timeout(500)


def empty_page_colours(page, tmp_path: Path) -> Colours:  # type: ignore[no-untyped-def]
    """The colours of an empty Meshcat page (the grid and background only), for contrast."""
    from sim.view import start_meshcat

    meshcat = start_meshcat()
    html = tmp_path / "empty.html"
    html.write_text(meshcat.StaticHtml())
    del meshcat
    gc.collect()  # Meshcat must be dropped on the thread that made it
    page.route("http*://**", lambda route: route.abort())
    page.goto(html.resolve().as_uri())
    page.wait_for_function("() => window.viewer !== undefined", timeout=60_000)
    page.wait_for_timeout(1000)
    return screenshot(page, "empty-meshcat")[1]
