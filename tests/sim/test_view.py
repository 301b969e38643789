"""Meshcat: a PREVIEW run recorded into one self-contained HTML page."""

from __future__ import annotations

import gc
from collections.abc import Iterator
from pathlib import Path

import pytest
from pydrake.geometry import Meshcat

from sim.errors import SimError
from sim.station import Mode
from sim.view import start_meshcat, write_html
from tests.sim.conftest import pick_and_place, run, world


@pytest.fixture
def meshcat() -> Iterator[Meshcat]:
    """A Meshcat on localhost, destroyed on this thread: Meshcat aborts the process when the
    garbage collector happens to drop it on another one."""
    m = start_meshcat()
    yield m
    del m
    gc.collect()


def test_a_preview_run_records_into_an_offline_html_page(tmp_path: Path, meshcat: Meshcat) -> None:
    assert meshcat.web_url().startswith("http://localhost:")
    w = world(Mode.PREVIEW, meshcat=meshcat)
    w.start_recording()
    run(pick_and_place(w))
    size = write_html(w.recording_html(), tmp_path / "demo.html")
    html = (tmp_path / "demo.html").read_text()
    assert '<script src="http' not in html  # nothing to fetch: plays offline
    # About 2.2 MB of viewer plus 0.1 MB per simulated second: the animation is in it.
    assert size > 2.2e6 + 0.05e6 * w.time
    del w


def test_views_only_where_they_can_work(meshcat: Meshcat) -> None:
    with pytest.raises(ValueError, match="FAST_PREVIEW has no view"):
        world(Mode.FAST_PREVIEW, meshcat=meshcat)
    with pytest.raises(ValueError, match="stepped on Meshcat's thread"):
        world(Mode.PREVIEW, meshcat=meshcat, run_in_thread=True)
    with pytest.raises(SimError, match="no Meshcat view"):
        world(Mode.PREVIEW).start_recording()
