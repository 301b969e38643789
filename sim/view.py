"""Meshcat for watching a world: live on localhost, or recorded into one offline HTML file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams

CAMERA = np.array([1.6, -1.3, 1.1])  # m, in the world: off the table's front right corner
CAMERA_TARGET = np.array([0.35, 0.0, 0.1])  # between the arm's base and its work area


def start_meshcat(port: int | None = None) -> Meshcat:
    """A Meshcat server on localhost only (the first free port from 7000 unless given); its
    page and scripts come from the Drake wheel, so it works offline."""
    params = MeshcatParams(host="localhost")
    if port is not None:
        params.port = port
    meshcat = Meshcat(params)
    # Meshcat's default camera looks at the origin from 6 m away, where a 5 cm box is a few
    # pixels: look at the table from its corner instead (the camera travels in the recording).
    meshcat.SetCameraPose(camera_in_world=CAMERA, target_in_world=CAMERA_TARGET)
    meshcat.SetProperty("/Axes", "visible", False)  # the world triad would hide the arm's base
    return meshcat


def write_html(html: str, path: Path) -> int:
    """Write a recording page (`World.recording_html()`); its size in bytes."""
    data = html.encode()
    Path(path).write_bytes(data)
    return len(data)
