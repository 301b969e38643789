"""Scene files: the typed schema (`Scene`) and loading from `sim/scenes/*.yaml`.

The schema is read with Drake's typed YAML loader, which rejects unknown fields. It uses
runtime type annotations, so this module must not use `from __future__ import annotations`.
"""

import dataclasses
import math
import re
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from sim.models import MODELS_DIR

SCENES_DIR = Path(__file__).resolve().parent / "scenes"
SCENE_NAME = re.compile(r"^[A-Za-z0-9_-]{1,64}$")
CONTACT_MODELS = ("hydroelastic_with_fallback", "hydroelastic", "point")
APPROXIMATIONS = ("lagged", "sap", "similar")


class SceneError(ValueError):
    """A scene file is missing or inconsistent."""


class SceneExistsError(SceneError):
    """Saving would replace an existing scene file."""


@dataclasses.dataclass
class SceneObject:
    """A pickable cube. `position` is its centre in the world frame, `yaw` about world z."""

    name: str = ""
    size: float = 0.05
    mass: float = 0.2
    position: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    yaw: float = 0.0

    @property
    def model_file(self) -> Path:
        """The SDF model of this cube (one file per edge length)."""
        return MODELS_DIR / f"box_{round(self.size * 1000)}mm.sdf"


@dataclasses.dataclass
class Place:
    """Where an object may be put: the point on the supporting surface under its bottom centre,
    and the yaw it should end with."""

    position: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    yaw: float = 0.0


@dataclasses.dataclass
class Settings:
    """Simulation settings. `tick` is the unit in which time advances (a multiple of
    `time_step`); 10 ms hydroelastic with the lagged approximation is the CI setting."""

    time_step: float = 0.01
    tick: float = 0.01
    contact_model: str = "hydroelastic_with_fallback"
    discrete_contact_approximation: str = "lagged"


@dataclasses.dataclass
class Scene:
    """A cell: settings, the objects on the table and the named places."""

    name: str = ""
    settings: Settings = dataclasses.field(default_factory=Settings)
    arm_home: list[float] = dataclasses.field(
        default_factory=lambda: [0.0, 0.3, 0.0, 1.5, 0.0, 1.3, 0.0]
    )
    objects: list[SceneObject] = dataclasses.field(default_factory=list)
    places: dict[str, Place] = dataclasses.field(default_factory=dict)

    def object(self, name: str) -> SceneObject:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise KeyError(name)

    def validate(self) -> "Scene":
        """Check the scene is consistent; return it."""
        s = self.settings
        if not self.name:
            raise SceneError("a scene needs a name")
        if s.time_step <= 0 or s.tick <= 0:
            raise SceneError("time_step and tick must be positive")
        ratio = s.tick / s.time_step
        if abs(ratio - round(ratio)) > 1e-9:
            raise SceneError(f"tick {s.tick} is not a multiple of time_step {s.time_step}")
        if s.contact_model not in CONTACT_MODELS:
            raise SceneError(f"contact_model must be one of {CONTACT_MODELS}")
        if s.discrete_contact_approximation not in APPROXIMATIONS:
            raise SceneError(f"discrete_contact_approximation must be one of {APPROXIMATIONS}")
        if len(self.arm_home) != 7:
            raise SceneError("arm_home needs 7 joint positions")
        names = [o.name for o in self.objects]
        if len(set(names)) != len(names) or not all(names):
            raise SceneError(f"object names must be unique and non-empty: {names}")
        for obj in self.objects:
            if not obj.model_file.exists():
                raise SceneError(f"no model for a {obj.size} m cube ({obj.model_file.name})")
            if obj.mass <= 0 or len(obj.position) != 3:
                raise SceneError(f"object {obj.name!r}: mass > 0 and a 3-d position needed")
        for name, place in self.places.items():
            if len(place.position) != 3 or not math.isfinite(place.yaw):
                raise SceneError(f"place {name!r}: a 3-d position and a yaw needed")
        return self

    def with_settings(self, **changes: object) -> "Scene":
        """A copy with some settings changed (e.g. `time_step=0.002` for fidelity)."""
        settings = dataclasses.replace(self.settings, **changes)
        return dataclasses.replace(self, settings=settings).validate()


def load_scene(name_or_path: str | Path) -> Scene:
    """Load `sim/scenes/<name>.yaml`, or a scene file at the given path."""
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml"):
        path = SCENES_DIR / f"{name_or_path}.yaml"
    if not path.exists():
        known = sorted(p.stem for p in SCENES_DIR.glob("*.yaml"))
        raise SceneError(f"no scene {str(name_or_path)!r} (known: {', '.join(known)})")
    try:
        scene = yaml_load_typed(schema=Scene, filename=str(path))
    except RuntimeError as e:
        raise SceneError(f"{path.name}: {e}") from None
    return scene.validate()


def list_scenes(folder: Path = SCENES_DIR) -> list[Scene]:
    """Every scene file in `folder`, by name."""
    return [load_scene(path) for path in sorted(folder.glob("*.yaml"))]


def save_scene(scene: Scene, folder: Path = SCENES_DIR, *, overwrite: bool = False) -> Path:
    """Write `scene` as `<folder>/<scene.name>.yaml`; refuses to replace a file unless asked."""
    if not SCENE_NAME.match(scene.name):
        raise SceneError(f"scene name {scene.name!r}: use 1-64 letters, digits, '_' or '-'")
    scene.validate()
    path = folder / f"{scene.name}.yaml"
    if path.exists() and not overwrite:
        raise SceneExistsError(f"scene {scene.name!r} exists already ({path.name})")
    path.write_text(f"# Saved from a running world.\n{yaml_dump_typed(scene)}")
    return path
