"""The shipped models and scenes; no parser can ever download."""

from __future__ import annotations

import ast
import time
from pathlib import Path

import pytest
from pydrake.multibody.plant import MultibodyPlant

from sim.models import generate
from sim.scene import SCENES_DIR, SceneError, load_scene
from sim.station import make_parser

SIM = Path(__file__).resolve().parents[2] / "sim"


def test_drake_models_cannot_be_resolved() -> None:
    parser = make_parser(MultibodyPlant(0.0))
    assert not parser.package_map().Contains("drake_models")
    started = time.perf_counter()
    with pytest.raises(RuntimeError, match="unknown package 'drake_models'"):
        parser.AddModels(url="package://drake_models/iiwa_description/sdf/iiwa7_no_collision.sdf")
    assert time.perf_counter() - started < 1.0  # refused at once, no download attempt


def test_every_parser_in_sim_comes_from_make_parser() -> None:
    """A `Parser(...)` made anywhere else would still know the remote package."""
    made_in = []
    for path in sorted(SIM.rglob("*.py")):
        for function in ast.walk(ast.parse(path.read_text())):
            if not isinstance(function, ast.FunctionDef):
                continue
            for node in ast.walk(function):
                if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "Parser":
                    made_in.append(f"{path.name}:{function.name}")
    assert made_in == ["station.py:make_parser"]


def test_model_files_match_their_generator() -> None:
    assert generate.stale() == []


@pytest.mark.parametrize("path", sorted(SCENES_DIR.glob("*.yaml")), ids=lambda p: p.stem)
def test_scenes_load(path: Path) -> None:
    scene = load_scene(path.stem)
    assert scene.name == path.stem and scene.objects


def test_unknown_scene_names_the_known_ones() -> None:
    with pytest.raises(SceneError, match="pick_and_place"):
        load_scene("nowhere")


def test_a_scene_with_an_unknown_field_is_refused(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nobjects:\n  - name: box\n    colour: red\n")
    with pytest.raises(SceneError, match="colour"):
        load_scene(bad)
