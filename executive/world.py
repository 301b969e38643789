"""The executive's simulated cell: one `sim.World` at a time, its state as protobuf, scenes.

`WorldHost.current` is what the `sim.*` skills use (`sim_skills(host.current)`); `rebuild(mode)`
starts a fresh world from the scene, e.g. for an operation started in another simulation mode.
"""

from __future__ import annotations

import threading
from pathlib import Path

from executive_pb.executive.v1 import sim_pb2
from pydrake.math import RollPitchYaw

from executive.world_ids import INIT_WORLD, WORLD, WORLD_IDS
from sim.scene import SCENES_DIR, Scene, SceneError, list_scenes, load_scene, save_scene
from sim.snapshot import pose_to_proto
from sim.station import Mode
from sim.world import World

DEFAULT_SCENE = "pick_and_place"


def mode_for(simulation_mode: int) -> Mode:
    """The world mode for a StartOperation `simulation_mode` (unspecified: REALITY)."""
    return Mode(simulation_mode) if simulation_mode else Mode.REALITY


def scene_info(scene: Scene) -> sim_pb2.SceneInfo:
    return sim_pb2.SceneInfo(
        name=scene.name, objects=[o.name for o in scene.objects], places=sorted(scene.places)
    )


class WorldHost:
    """Holds the cell's World, built lazily from a scene file."""

    def __init__(
        self,
        scene: str | Path = DEFAULT_SCENE,
        mode: Mode = Mode.REALITY,
        *,
        scenes_dir: Path = SCENES_DIR,
        **world_options: object,
    ) -> None:
        self._scene = scene
        self._mode = mode
        self._scenes_dir = scenes_dir
        self._options = world_options
        self._world: World | None = None
        self._lock = threading.Lock()

    @property
    def built(self) -> bool:
        return self._world is not None

    def has_scene(self, name: str) -> bool:
        return name not in WORLD_IDS and (self._scenes_dir / f"{name}.yaml").exists()

    def scene_names(self) -> list[str]:
        return sorted(path.stem for path in self._scenes_dir.glob("*.yaml"))

    def prepare(self, scene_id: str, simulation_mode: int) -> World:
        """The world for a run that starts now: scene `scene_id` freshly loaded, the scene the
        world was loaded from reloaded (`init_world`), or (no scene, `world`) the world as the
        last run left it, carried over into the StartOperation `simulation_mode` if that
        differs."""
        mode = mode_for(simulation_mode)
        with self._lock:
            if scene_id == INIT_WORLD:
                self._mode = mode
                self._world = self._build(mode)
            elif scene_id and scene_id != WORLD:
                self._scene, self._mode = scene_id, mode
                scene = load_scene(self._scene_path())
                world = self._world
                if world is not None and world.mode == mode and world.scene == scene:
                    # The same scene file in the same mode: put the built world back to the
                    # scene's start (a second or more to build; exactly the same state).
                    world.reset()
                else:
                    self._world = self._build(mode, scene)
            elif self._world is None or self._world.mode != mode:
                carried = self._world.current_scene(self._world.scene.name) if self._world else None
                self._mode = mode
                self._world = (
                    World(carried, mode, **self._world_options(mode))  # type: ignore[arg-type]
                    if carried is not None
                    else self._build(mode)
                )
            assert self._world is not None
            return self._world

    def restore(self, snapshot: sim_pb2.WorldSnapshot) -> World:
        """The world put back into `snapshot` (rebuilt first if its scene or mode differ)."""
        with self._lock:
            world = self._world
            if (
                world is None
                or world.scene.name != snapshot.scene
                or int(world.mode) != snapshot.mode
            ):
                self._scene, self._mode = snapshot.scene, Mode(snapshot.mode)
                world = self._world = self._build(self._mode)
            world.restore(snapshot)
            return world

    def current(self) -> World:
        """The world, built on first use."""
        with self._lock:
            if self._world is None:
                self._world = self._build(self._mode)
            return self._world

    def rebuild(self, mode: Mode | None = None) -> World:
        """A fresh world from the scene (in `mode`, default: the present one)."""
        with self._lock:
            self._mode = mode or self._mode
            self._world = self._build(self._mode)
            return self._world

    def _scene_path(self) -> Path:
        path = Path(self._scene)
        if path.suffix not in (".yaml", ".yml"):
            path = self._scenes_dir / f"{self._scene}.yaml"
        return path

    def _build(self, mode: Mode, scene: Scene | None = None) -> World:
        scene = scene or load_scene(self._scene_path())
        return World(scene, mode, **self._world_options(mode))  # type: ignore[arg-type]

    def _world_options(self, mode: Mode) -> dict[str, object]:
        if mode is Mode.FAST_PREVIEW:  # no view, as fast as possible
            return {k: v for k, v in self._options.items() if k not in ("meshcat", "realtime_rate")}
        return dict(self._options)

    @property
    def inline(self) -> bool:
        """A world with a live view must be built and stepped on the thread of its Meshcat
        (the event loop's), not in a worker thread."""
        return self._options.get("meshcat") is not None

    def state(self) -> sim_pb2.WorldState:
        world = self.current()
        out = sim_pb2.WorldState(
            scene=world.scene.name,
            mode=int(world.mode),
            tick=world.tick,
            time=world.time,
            arm_positions=world.arm_positions().tolist(),
            gripper_pose=pose_to_proto(world.gripper_pose()),
            gripper_opening=world.opening(),
            holding=world.holding or "",
            places=sorted(world.scene.places),
        )
        for name in world.object_names():
            X, obj = world.object_pose(name), world.object(name)
            out.objects.add(
                name=name,
                pose=pose_to_proto(X),
                yaw=RollPitchYaw(X.rotation()).yaw_angle(),
                size=obj.size,
                mass=obj.mass,
                held=world.holding == name,
            )
        return out

    def snapshot(self) -> sim_pb2.WorldSnapshot:
        return self.current().snapshot()

    def scenes(self) -> list[sim_pb2.SceneInfo]:
        return [scene_info(scene) for scene in list_scenes(self._scenes_dir)]

    def save_scene(self, name: str, *, overwrite: bool = False) -> tuple[sim_pb2.SceneInfo, Path]:
        """Save the world as it is now as scene `name` (never a world id)."""
        if name in WORLD_IDS:
            raise SceneError(f"scene name {name!r} is a world id of StartOperation; choose another")
        scene = self.current().current_scene(name)
        return scene_info(scene), save_scene(scene, self._scenes_dir, overwrite=overwrite)
