"""Meshcat for watching a world: live on localhost, or recorded into one offline HTML file."""

from __future__ import annotations

from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatParams


def start_meshcat(port: int | None = None) -> Meshcat:
    """A Meshcat server on localhost only (the first free port from 7000 unless given); its
    page and scripts come from the Drake wheel, so it works offline."""
    params = MeshcatParams(host="localhost")
    if port is not None:
        params.port = port
    return Meshcat(params)


def write_html(html: str, path: Path) -> int:
    """Write a recording page (`World.recording_html()`); its size in bytes."""
    data = html.encode()
    Path(path).write_bytes(data)
    return len(data)
