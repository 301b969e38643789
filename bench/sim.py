"""The simulated cell's speed, measured against its physics.

    python -m bench.sim [--repeat 3] [--record demo.html] [--no-latency] [--no-served]

The baseline, measured in the same run: the bare physics of the demo's motion. The REALITY demo
(sim.pick then sim.place) is run once through the skills with its commands captured; the same
REALITY diagram is then advanced through the same commands with one `AdvanceTo` per command (no
skills, no planning, no per-tick Python), and must end bit-identical to the run. The bare physics
of the scene at rest (arm still, box on the table) is shown too; contact while the box is held
costs more than that.

Tables: (1) the demo per mode with the skills called directly on an asyncio loop; (2) the served
configuration end to end: an `executive serve` child process, CreateOperation, StartOperation
(scene pick_and_place) and GetOperation polled until SUCCEEDED over gRPC, with the world's
stepping in the server's worker thread as served; (3) where the wall time of a served REALITY run
goes (physics, trajectory, grasp checks, checkpoints, log, planning, the rest), measured on an
embedded executive with timers around those calls; (4) GetOperation latency while the arm moves.
Goals are ratios to the bare physics of the same motion: served REALITY >= 0.8x, FAST_PREVIEW >=
20x, PREVIEW >= 5x (without a view). The scene is sim/scenes/pick_and_place.yaml: 10 ms
hydroelastic + lagged, the CI setting. `--record` also writes a PREVIEW run as a self-contained
Meshcat HTML page.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import dataclasses
import gc
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
from executive_pb.executive.v1 import sim_pb2
from rich.console import Console
from rich.table import Table

from sim.planning import ArmPlanner, forget_solutions
from sim.scene import load_scene
from sim.station import Mode, build_station
from sim.trajectory import JointPath
from sim.view import start_meshcat, write_html
from sim.world import World
from skills import SkillContext
from skills.sim import sim_skills

SCENE = "pick_and_place"
ROOT = Path(__file__).resolve().parents[1]
DEMO_TREE = ROOT / "examples" / "pick_and_place.textproto"
# Ratios to the bare physics of the same motion, measured in the same run.
GOALS = {"served REALITY": 0.8, "FAST_PREVIEW": 20.0, "PREVIEW": 5.0}


async def demo(world: World) -> None:
    skills = {s.id: s for s in sim_skills()}
    for skill_id, params in [
        ("sim.pick", sim_pb2.PickParams(object="box")),
        ("sim.place", sim_pb2.PlaceParams(object="box", place="target")),
    ]:
        ctx = SkillContext(call_id="bench", skill_id=skill_id, world=world)
        await skills[skill_id].execute(params, ctx)


@dataclasses.dataclass(frozen=True)
class Sample:
    wall: float
    simulated: float
    bare: float  # the bare physics of the same motion, measured just before

    @property
    def ratio(self) -> float:
        return self.bare / self.wall


class Timers:
    """Wall time spent in named groups of calls, by wrapping those methods for a while."""

    def __init__(self, groups: dict[str, list[tuple[type, str]]]) -> None:
        self.seconds = dict.fromkeys(groups, 0.0)
        self.calls = dict.fromkeys(groups, 0)
        self._groups = groups
        self._originals: list[tuple[type, str, object]] = []
        self._local = threading.local()

    def __enter__(self) -> Timers:
        for group, methods in self._groups.items():
            for owner, name in methods:
                original = owner.__dict__[name]
                self._originals.append((owner, name, original))
                setattr(owner, name, self._timed(group, original))
        return self

    def _timed(self, group: str, original):  # type: ignore[no-untyped-def]
        timers, local = self, self._local

        def timed(*args, **kwargs):  # type: ignore[no-untyped-def]
            if getattr(local, "depth", 0):  # nested in a timed call: counted there
                return original(*args, **kwargs)
            local.depth = 1
            started = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                local.depth = 0
                timers.seconds[group] += time.perf_counter() - started
                timers.calls[group] += 1

        if asyncio.iscoroutinefunction(original):

            async def timed_async(*args, **kwargs):  # type: ignore[no-untyped-def]
                started = time.perf_counter()
                try:
                    return await original(*args, **kwargs)
                finally:
                    timers.seconds[group] += time.perf_counter() - started
                    timers.calls[group] += 1

            return timed_async
        return timed

    def __exit__(self, *exc: object) -> None:
        for owner, name, original in reversed(self._originals):
            setattr(owner, name, original)


def planning_timers() -> Timers:
    return Timers({"planning": [(ArmPlanner, "plan_line"), (ArmPlanner, "check_reachable")]})


def run_mode(mode: Mode, run_in_thread: bool = False, **options: object) -> dict[str, float]:
    started = time.perf_counter()
    world = World.from_scene(SCENE, mode, run_in_thread=run_in_thread, **options)
    built = time.perf_counter()
    with planning_timers() as timers:
        asyncio.run(demo(world))
    wall = time.perf_counter() - built
    return {
        "build": built - started,
        "wall": wall,
        "sim": world.time,
        "plan": timers.seconds["planning"],
    }


def demo_commands() -> tuple[list[tuple[int, JointPath, JointPath]], int, np.ndarray]:
    """The REALITY demo's commands as (tick, arm, gripper) at each change, its last tick and
    its final positions."""
    changes: list[tuple[int, JointPath, JointPath]] = []
    world = World.from_scene(SCENE, Mode.REALITY)
    original = World.step

    def step(self: World, ticks: int = 1) -> None:
        arm, gripper = self.commands
        if not changes or changes[-1][1] is not arm or changes[-1][2] is not gripper:
            changes.append((self.tick, arm, gripper))
        original(self, ticks)

    World.step = step  # type: ignore[method-assign]
    try:
        asyncio.run(demo(world))
    finally:
        World.step = original  # type: ignore[method-assign]
    return changes, world.tick, world.state_vector()


def bare_physics(
    changes: list[tuple[int, JointPath, JointPath]], last_tick: int, expected: np.ndarray | None
) -> float:
    """Wall seconds for the bare REALITY diagram through `changes` (one AdvanceTo each); the
    end state must equal `expected` bit for bit."""
    station = build_station(load_scene(SCENE), Mode.REALITY)
    simulator, tick = station.simulator, load_scene(SCENE).settings.tick
    assert simulator is not None and station.arm_source and station.gripper_source
    started = time.perf_counter()
    for at, arm, gripper in changes:
        simulator.AdvanceTo(at * tick, interruptible=False)
        station.arm_source.UpdateTrajectory(arm.polynomial())
        station.gripper_source.UpdateTrajectory(gripper.polynomial())
        station.context.SetTime(station.context.get_time())  # drop outputs cached at this time
    simulator.AdvanceTo(last_tick * tick, interruptible=False)
    wall = time.perf_counter() - started
    plant, ctx = station.plant, station.plant_context
    if expected is not None:
        got = np.concatenate([plant.GetPositions(ctx), plant.GetVelocities(ctx)])
        assert np.array_equal(got, expected), "the bare replay differs from the run"
    return wall


def record(path: Path) -> int:
    meshcat = start_meshcat()
    world = World.from_scene(SCENE, Mode.PREVIEW, meshcat=meshcat)
    world.start_recording()
    asyncio.run(demo(world))
    return write_html(world.recording_html(), path)


# --- the served configuration -------------------------------------------------------------


@contextlib.contextmanager
def served_executive(db: Path) -> Iterator[str]:
    """`executive serve` as a child process on a free port; its address."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "executive.cli", "serve", "--db", str(db), "--listen",
         "127.0.0.1:0"],
        cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        assert proc.stdout is not None
        for raw in proc.stdout:
            if match := re.search(r"serving on (\S+)", raw.decode()):
                yield match.group(1)
                break
        else:
            raise RuntimeError("executive serve exited before serving")
    finally:
        proc.terminate()
        proc.wait(30)


def served_runs(client, mode: Mode, runs: int, bare: Callable[[], float]) -> list[Sample]:  # type: ignore[no-untyped-def]
    """Per run: wall seconds from StartOperation to SUCCEEDED seen, simulated seconds, and the
    bare physics measured just before."""
    from executive_pb.executive.v1 import sim_pb2_grpc
    from executive_pb.intrinsic.executive.run_metadata_pb2 import RunMetadata

    from executive.client import state_of

    world = sim_pb2_grpc.WorldStub(client.channel)
    tree = demo_tree()
    out = []
    for _ in range(runs):
        baseline = bare()
        op = client.create(tree)
        started = time.perf_counter()
        client.start(op.name, scene_id=SCENE, simulation_mode=int(mode))
        done = client.wait_for(op.name, lambda o: o.done, timeout=300, poll=0.002)
        wall = time.perf_counter() - started
        assert state_of(done) == RunMetadata.SUCCEEDED, f"the served demo ended {state_of(done)}"
        out.append(Sample(wall, world.GetWorld(sim_pb2.GetWorldRequest()).time, baseline))
        client.delete(op.name)
    return out


def demo_tree():  # type: ignore[no-untyped-def]
    from executive_pb.intrinsic.executive import behavior_tree_pb2
    from google.protobuf import text_format

    return text_format.Parse(DEMO_TREE.read_text(), behavior_tree_pb2.BehaviorTree())


def served(runs: int, bare: Callable[[], float]) -> dict[Mode, list[Sample]]:
    """Served demo runs per mode, on one `executive serve` (the first run of each mode builds
    its world and solves its IK; the later ones reuse both)."""
    from executive.client import ExecutiveClient

    results = {}
    with (
        tempfile.TemporaryDirectory() as tmp,
        served_executive(Path(tmp) / "bench.db") as address,
        ExecutiveClient(address) as client,
    ):
        for mode in (Mode.REALITY, Mode.PREVIEW, Mode.FAST_PREVIEW):
            results[mode] = served_runs(client, mode, runs, bare)
    return results


def split(runs: int) -> tuple[Timers, float, float]:
    """Where a served REALITY run's wall time goes: timers over `runs` runs on an embedded
    executive (the served configuration, in this process); (timers, wall, simulated)."""
    from executive_pb.executive.v1 import sim_pb2_grpc

    from eventstore.sql import SQLRecorder
    from executive.client import ExecutiveClient
    from executive.runtime import EmbeddedExecutive, ServeConfig
    from sim.trajectory import Sampler

    groups = {
        "physics (World.step)": [(World, "step")],
        "trajectory (commands, sampling)": [
            (World, "begin_plan"),
            (World, "begin_joints"),
            (World, "begin_gripper"),
            (Sampler, "position"),
            (Sampler, "velocity"),
        ],
        "grasp checks": [(World, "check_grasp"), (World, "finished"), (World, "finish_close")],
        "checkpoints (World.snapshot)": [(World, "snapshot")],
        "log (append)": [(SQLRecorder, "append")],
        "planning (IK)": [(ArmPlanner, "plan_line"), (ArmPlanner, "check_reachable")],
        "building the world": [(World, "__init__")],
    }
    tree = demo_tree()
    wall = simulated = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        config = ServeConfig(db=Path(tmp) / "bench.db", listen="127.0.0.1:0", scene=SCENE)
        with (
            EmbeddedExecutive(config) as embedded,
            ExecutiveClient(embedded.address) as client,
            Timers(groups) as timers,
        ):
            world = sim_pb2_grpc.WorldStub(client.channel)
            for _ in range(runs):
                op = client.create(tree)
                started = time.perf_counter()
                client.start(op.name, scene_id=SCENE, simulation_mode=int(Mode.REALITY))
                client.wait_for(op.name, lambda o: o.done, timeout=300, poll=0.002)
                wall += time.perf_counter() - started
                simulated += world.GetWorld(sim_pb2.GetWorldRequest()).time
                client.delete(op.name)
    return timers, wall, simulated


# --- GetOperation while the arm moves -----------------------------------------------------


def _poll(client, name: str, until, out: list[float]) -> None:  # type: ignore[no-untyped-def]
    while not until.is_set():
        t0 = time.perf_counter()
        client.get(name)
        out.append((time.perf_counter() - t0) * 1000.0)


def _quantiles(ms: list[float]) -> tuple[float, float, float]:
    q = statistics.quantiles(ms, n=100)
    return q[49], q[98], max(ms)


def latency_while_moving(runs: int = 3) -> tuple[list[float], list[float]]:
    """GetOperation latencies (ms) while the arm moves, and at rest, on one executive."""
    import tempfile
    import threading

    from executive.client import ExecutiveClient
    from executive.runtime import EmbeddedExecutive, ServeConfig

    moving: list[float] = []
    idle: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        config = ServeConfig(db=Path(tmp) / "bench.db", listen="127.0.0.1:0", scene=SCENE)
        with EmbeddedExecutive(config) as embedded, ExecutiveClient(embedded.address) as client:
            for _ in range(runs):
                op = client.create(demo_tree())
                client.start(op.name, scene_id=SCENE, simulation_mode=int(Mode.REALITY))
                done = threading.Event()
                poller = threading.Thread(target=_poll, args=(client, op.name, done, moving))
                poller.start()
                client.wait_for(op.name, lambda o: o.done, timeout=120, poll=0.05)
                done.set()
                poller.join()
                # At rest: the same polling for about as long, nothing running.
                done = threading.Event()
                poller = threading.Thread(target=_poll, args=(client, op.name, done, idle))
                poller.start()
                time.sleep(1.0)
                done.set()
                poller.join()
                client.delete(op.name)
    return moving, idle


def _verdict(label: str, ratio: float) -> str:
    goal = GOALS.get(label)
    return "" if goal is None else f"≥ {goal:g}x {'ok' if ratio >= goal else 'MISSED'}"


def _row(table: Table, label: str, samples: list[Sample], goal: str, plan: str = "") -> None:
    wall = statistics.median(s.wall for s in samples)
    ratio = statistics.median(s.ratio for s in samples)
    simulated = samples[0].simulated
    table.add_row(label, f"{wall:.3f}", f"{simulated / wall:.1f}x", f"{ratio:.2f}x", plan,
                  _verdict(goal, ratio))  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (median taken)")
    parser.add_argument("--record", type=Path, help="also write a PREVIEW recording here")
    parser.add_argument("--no-latency", action="store_true", help="skip the GetOperation table")
    parser.add_argument("--no-served", action="store_true", help="skip the served tables")
    args = parser.parse_args()
    console = Console(width=140)

    changes, last_tick, expected = demo_commands()
    simulated = last_tick * load_scene(SCENE).settings.tick

    def bare() -> float:
        return bare_physics(changes, last_tick, expected)

    title = (
        f"pick-and-place demo ({simulated:.2f} s simulated), scene {SCENE}, median of "
        f"{args.repeat}; each run's ratio is to the bare physics measured just before it"
    )
    table = Table(title=title)
    for column in ("", "wall s", "real-time factor", "vs bare physics", "planning s", "goal"):
        table.add_column(column, justify="right" if column else "left")
    baseline = [Sample(bare(), simulated, 0.0) for _ in range(args.repeat)]
    at_rest = [bare_physics(changes[:1], last_tick, None) for _ in range(args.repeat)]
    table.add_row("baseline: bare physics of the same motion",
                  f"{statistics.median(s.wall for s in baseline):.3f}",
                  f"{simulated / statistics.median(s.wall for s in baseline):.1f}x", "1.00x",
                  "-", "")  # fmt: skip
    table.add_row("bare physics at rest (for reference)", f"{statistics.median(at_rest):.3f}",
                  f"{simulated / statistics.median(at_rest):.1f}x", "", "-", "")  # fmt: skip
    rows = [
        ("REALITY, skills on the loop", Mode.REALITY, False, False),
        ("REALITY, stepping in a thread", Mode.REALITY, True, False),
        ("PREVIEW (no view)", Mode.PREVIEW, False, True),
        ("FAST_PREVIEW, IK solved afresh", Mode.FAST_PREVIEW, False, True),
        ("FAST_PREVIEW, run again (IK remembered)", Mode.FAST_PREVIEW, False, False),
    ]
    for label, mode, threaded, afresh in rows:
        samples, plans = [], []
        for _ in range(args.repeat):
            if afresh:
                forget_solutions()
            before = bare()
            run = run_mode(mode, threaded)
            samples.append(Sample(run["wall"], run["sim"], before))
            plans.append(run["plan"])
        goal = label.split(",")[0].split(" (")[0]
        _row(table, label, samples, goal, f"{statistics.median(plans):.3f}")
    meshcat = start_meshcat()
    viewed = [run_mode(Mode.PREVIEW, meshcat=meshcat) for _ in range(args.repeat)]
    wall = statistics.median(r["wall"] for r in viewed)
    rtf = simulated / wall
    table.add_row("PREVIEW with a Meshcat view (unpaced)", f"{wall:.3f}", f"{rtf:.1f}x", "",
                  "", f"≥ 1x real time {'ok' if rtf >= 1 else 'MISSED'}")  # fmt: skip
    del meshcat
    gc.collect()  # Meshcat must be dropped on the thread that made it
    if not args.no_served:
        for mode, samples in served(args.repeat + 1, bare).items():
            name = f"served {mode.name}"
            _row(table, f"{name}, first run (builds the world, solves IK)", samples[:1], "")
            _row(table, f"{name}, later runs", samples[1:], name)
    console.print(table)
    print("served: an `executive serve` child process, CreateOperation, then StartOperation to "
          "SUCCEEDED seen by GetOperation (polled every 2 ms) over gRPC")  # fmt: skip

    if not args.no_served:
        timers, wall, sim_total = split(args.repeat)
        ticks = sim_total / load_scene(SCENE).settings.tick
        title = (
            f"where a served REALITY run's wall time goes (embedded executive, {args.repeat} "
            f"runs, the first builds the world)"
        )
        cost = Table(title=title)
        for column in ("", "calls per run", "s per run", "µs per tick", "share"):
            cost.add_column(column, justify="right" if column else "left")
        accounted = 0.0
        for group, seconds in timers.seconds.items():
            accounted += seconds
            cost.add_row(group, f"{timers.calls[group] / args.repeat:.0f}",
                         f"{seconds / args.repeat:.3f}", f"{seconds / ticks * 1e6:.0f}",
                         f"{seconds / wall:.0%}")  # fmt: skip
        rest = wall - accounted
        cost.add_row("the rest (event loop, gRPC, thread hand-offs, engine)", "",
                     f"{rest / args.repeat:.3f}", f"{rest / ticks * 1e6:.0f}",
                     f"{rest / wall:.0%}")  # fmt: skip
        console.print(cost)

    if not args.no_latency:
        moving, idle = latency_while_moving(args.repeat)
        lat = Table(title="GetOperation over gRPC while the arm moves (REALITY demo)")
        for column in ("", "calls", "p50 ms", "p99 ms", "max ms"):
            lat.add_column(column, justify="right" if column else "left")
        for label, ms in (("arm moving", moving), ("baseline: at rest", idle)):
            p50, p99, worst = _quantiles(ms)
            lat.add_row(label, str(len(ms)), f"{p50:.2f}", f"{p99:.2f}", f"{worst:.1f}")
        ratio = _quantiles(moving)[1] / _quantiles(idle)[1]
        console.print(lat)
        print(f"p99 moving / at rest: {ratio:.2f} (goal: moving p99 well under 50 ms)")
    if args.record:
        size = record(args.record)
        print(f"recording: {args.record} ({size / 1e6:.1f} MB, plays offline)")


if __name__ == "__main__":
    main()
