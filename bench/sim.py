"""Real-time factor of the pick-and-place demo in each simulation mode.

    python -m bench.sim [--repeat 3] [--record demo.html] [--no-latency]

Each mode runs the demo (sim.pick then sim.place, the skills called directly on an asyncio
loop, one tick per step) on a freshly built world; the figure is simulated time / wall time of
the run (building the world is reported separately). The baseline, measured in the same run,
is the bare physics: the same REALITY diagram advanced over the same simulated time in one
`AdvanceTo` call, arm holding still and the box resting on the table, no skills, no planning,
no per-tick Python. The scene is sim/scenes/pick_and_place.yaml: 10 ms hydroelastic + lagged,
the CI setting. `--record` also writes a PREVIEW run as a self-contained Meshcat HTML page.

The second table is GetOperation latency over gRPC from a client polling an embedded executive
while it runs the demo in REALITY (the arm moving), next to the same polling of the same
executive at rest: the simulator must not stall the server.
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import time
from pathlib import Path

from executive_pb.executive.v1 import sim_pb2
from rich.console import Console
from rich.table import Table

from sim.planning import ArmPlanner
from sim.scene import load_scene
from sim.station import Mode, build_station
from sim.view import start_meshcat, write_html
from sim.world import World
from skills import SkillContext
from skills.sim import sim_skills

SCENE = "pick_and_place"
GOALS = {Mode.REALITY: 10.0, Mode.FAST_PREVIEW: 50.0}


async def demo(world: World) -> None:
    skills = {s.id: s for s in sim_skills()}
    for skill_id, params in [
        ("sim.pick", sim_pb2.PickParams(object="box")),
        ("sim.place", sim_pb2.PlaceParams(object="box", place="target")),
    ]:
        ctx = SkillContext(call_id="bench", skill_id=skill_id, world=world)
        await skills[skill_id].execute(params, ctx)


class PlanTimer:
    """Wall time spent in IK planning during a run (wraps the planner's entry points)."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self._originals = {n: getattr(ArmPlanner, n) for n in ("plan_line", "check_reachable")}

    def __enter__(self) -> PlanTimer:
        for name, original in self._originals.items():

            def timed(*args, _original=original, **kwargs):
                started = time.perf_counter()
                try:
                    return _original(*args, **kwargs)
                finally:
                    self.seconds += time.perf_counter() - started

            setattr(ArmPlanner, name, timed)
        return self

    def __exit__(self, *exc: object) -> None:
        for name, original in self._originals.items():
            setattr(ArmPlanner, name, original)


def run_mode(mode: Mode, run_in_thread: bool = False) -> dict[str, float]:
    started = time.perf_counter()
    world = World.from_scene(SCENE, mode, run_in_thread=run_in_thread)
    built = time.perf_counter()
    with PlanTimer() as planning:
        asyncio.run(demo(world))
    wall = time.perf_counter() - built
    return {"build": built - started, "wall": wall, "sim": world.time, "plan": planning.seconds}


def baseline(simulated: float) -> float:
    """Wall seconds for `simulated` seconds of the bare REALITY diagram in one AdvanceTo."""
    station = build_station(load_scene(SCENE), Mode.REALITY)
    assert station.simulator is not None
    started = time.perf_counter()
    station.simulator.AdvanceTo(simulated, interruptible=False)
    return time.perf_counter() - started


def record(path: Path) -> int:
    meshcat = start_meshcat()
    world = World.from_scene(SCENE, Mode.PREVIEW, meshcat=meshcat)
    world.start_recording()
    asyncio.run(demo(world))
    return write_html(world.recording_html(), path)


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

    from google.protobuf import text_format

    from executive.client import ExecutiveClient
    from executive.runtime import EmbeddedExecutive, ServeConfig

    text = (
        Path(__file__).resolve().parents[1] / "examples" / "pick_and_place.textproto"
    ).read_text()
    moving: list[float] = []
    idle: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        config = ServeConfig(db=Path(tmp) / "bench.db", listen="127.0.0.1:0", scene=SCENE)
        with EmbeddedExecutive(config) as embedded, ExecutiveClient(embedded.address) as client:
            from executive_pb.intrinsic.executive import behavior_tree_pb2

            for _ in range(runs):
                op = client.create(text_format.Parse(text, behavior_tree_pb2.BehaviorTree()))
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per mode (median taken)")
    parser.add_argument("--record", type=Path, help="also write a PREVIEW recording here")
    parser.add_argument("--no-latency", action="store_true", help="skip the GetOperation table")
    args = parser.parse_args()

    rows = [
        ("REALITY", Mode.REALITY, False),
        ("REALITY, stepping in a thread", Mode.REALITY, True),
        ("PREVIEW (no view attached)", Mode.PREVIEW, False),
        ("FAST_PREVIEW", Mode.FAST_PREVIEW, False),
    ]
    table = Table(title=f"pick-and-place demo, scene {SCENE} (median of {args.repeat})")
    for column in (
        "mode",
        "simulated s",
        "wall s",
        "real-time factor",
        "planning s",
        "build s",
        "goal",
    ):
        table.add_column(column, justify="right" if column != "mode" else "left")
    simulated = 0.0
    for label, mode, threaded in rows:
        runs = [run_mode(mode, threaded) for _ in range(args.repeat)]
        wall = statistics.median(r["wall"] for r in runs)
        simulated = runs[0]["sim"]
        goal = GOALS.get(mode) if not threaded else None
        rtf = simulated / wall
        verdict = "" if goal is None else f"≥ {goal:g}x {'ok' if rtf >= goal else 'MISSED'}"
        table.add_row(
            label,
            f"{simulated:.2f}",
            f"{wall:.3f}",
            f"{rtf:.1f}x",
            f"{statistics.median(r['plan'] for r in runs):.3f}",
            f"{statistics.median(r['build'] for r in runs):.3f}",
            verdict,
        )
    base = statistics.median(baseline(simulated) for _ in range(args.repeat))
    table.add_row(
        "baseline: bare physics, one AdvanceTo",
        f"{simulated:.2f}",
        f"{base:.3f}",
        f"{simulated / base:.1f}x",
        "-",
        "-",
        "",
    )
    Console(width=130).print(table)
    if not args.no_latency:
        moving, idle = latency_while_moving(args.repeat)
        lat = Table(title="GetOperation over gRPC while the arm moves (REALITY demo)")
        for column in ("", "calls", "p50 ms", "p99 ms", "max ms"):
            lat.add_column(column, justify="right" if column else "left")
        for label, ms in (("arm moving", moving), ("baseline: at rest", idle)):
            p50, p99, worst = _quantiles(ms)
            lat.add_row(label, str(len(ms)), f"{p50:.2f}", f"{p99:.2f}", f"{worst:.1f}")
        ratio = _quantiles(moving)[1] / _quantiles(idle)[1]
        Console(width=130).print(lat)
        print(f"p99 moving / at rest: {ratio:.2f} (goal: moving p99 well under 50 ms)")
    if args.record:
        size = record(args.record)
        print(f"recording: {args.record} ({size / 1e6:.1f} MB, plays offline)")


if __name__ == "__main__":
    main()
