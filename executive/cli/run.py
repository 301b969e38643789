"""`executive run TREE`: load a tree, run it to the end with live progress, print the outcome."""

from __future__ import annotations

import argparse
import sys
import time
from typing import TYPE_CHECKING

from rich.markup import escape

from executive.cli._common import DEFAULT_DB, console, describe_stop

if TYPE_CHECKING:
    from executive_pb.executive.v1 import sim_pb2_grpc
    from executive_pb.intrinsic.executive import behavior_tree_pb2
    from google.longrunning import operations_pb2
    from rich.table import Table

    from executive.client import ExecutiveClient

SIM_MODE_NAMES = ("reality", "preview", "fast-preview")
PROGRESS_HZ = 8


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="load a tree, run it to the end, print the outcome")
    p.add_argument("tree", help="behavior tree as .textproto or .json")
    p.add_argument("--server", help="HOST:PORT of a running executive (default: embedded)")
    p.add_argument("--db", default=DEFAULT_DB, help="log of the embedded executive")
    p.add_argument("--timeout", type=float, default=600.0, help="seconds to wait")
    p.add_argument(
        "--step-wise",
        action="store_true",
        help="suspend after every node; on a terminal you step interactively, otherwise the run "
        "stops at the first suspension (continue with `executive ops step|next|continue`)",
    )
    p.add_argument("--scene", default="", help="scene to start from (sim runs; default: as left)")
    p.add_argument(
        "--sim-mode",
        choices=SIM_MODE_NAMES,
        default="reality",
        help="REALITY = contact physics; PREVIEW / FAST_PREVIEW = kinematic (default %(default)s)",
    )
    p.add_argument("--recording", help="sim runs: also write the run as a 3D HTML page here")
    p.add_argument(
        "-q", "--quiet", action="store_true", help="print only the outcome (no live progress)"
    )
    p.set_defaults(handler=cmd_run)


class Progress:
    """What a person watching a run wants to see, redrawn as it polls: the node running now,
    elapsed wall time and, for a sim run, simulated time (from the World service)."""

    def __init__(self, client: ExecutiveClient, tree: behavior_tree_pb2.BehaviorTree) -> None:
        from bt.model import TreeIndex

        self._client = client
        self._started = time.monotonic()
        index = TreeIndex(tree)
        self._sim = any(
            info.kind == "task" and info.node.task.call_behavior.skill_id.startswith("sim.")
            for info in index.nodes.values()
        )
        self._world: sim_pb2_grpc.WorldStub | None = None

    def table(self, op: operations_pb2.Operation) -> Table:
        from executive_pb.intrinsic.executive import run_metadata_pb2
        from rich.table import Table
        from rich.text import Text

        from executive.cli.tree_view import state_text
        from executive.client import metadata_of

        md = metadata_of(op)
        table = Table(show_header=False, box=None)
        table.add_row("operation", Text(op.name))
        table.add_row(
            "state", state_text(run_metadata_pb2.RunMetadata.State.Name(md.operation_state))
        )
        table.add_row("running", Text(", ".join(running_now(md.behavior_tree)[:4]) or "-"))
        table.add_row("elapsed", f"{time.monotonic() - self._started:.1f} s")
        if self._sim:
            sim_time = self._sim_time()
            table.add_row("simulated", "-" if sim_time is None else f"{sim_time:.2f} s")
        return table

    def _sim_time(self) -> float | None:
        import grpc
        from executive_pb.executive.v1 import sim_pb2, sim_pb2_grpc

        if self._world is None:
            self._world = sim_pb2_grpc.WorldStub(self._client.channel)
        try:
            return float(self._world.GetWorld(sim_pb2.GetWorldRequest(), timeout=1).time)
        except grpc.RpcError:  # no cell on this server, or busy: show the rest
            return None


def running_now(tree: behavior_tree_pb2.BehaviorTree) -> list[str]:
    """The deepest running nodes (the tasks being executed, or the node that is deciding)."""
    from executive_pb.intrinsic.executive import behavior_tree_pb2

    from bt.model import TreeIndex

    running = behavior_tree_pb2.BehaviorTree.Node.RUNNING
    index = TreeIndex(tree)
    found = []
    for key, info in index.nodes.items():
        if info.node.state != running:
            continue
        if any(index.info(child).node.state == running for child in info.children):
            continue
        skill = info.node.task.call_behavior.skill_id if info.kind == "task" else info.kind
        found.append(f"{info.node.name or skill} #{key[1]}")
    return found


def _outcome(op: operations_pb2.Operation) -> int:
    from executive_pb.intrinsic.executive import run_metadata_pb2

    from executive.cli.summary import why_stopped
    from executive.client import metadata_of

    state = run_metadata_pb2.RunMetadata.State
    md = metadata_of(op)
    seconds = md.execution_time.ToTimedelta().total_seconds()
    if md.operation_state == state.SUCCEEDED:
        console.print(f"[green]SUCCEEDED[/] {escape(op.name)} in {seconds:.3f} s")
        return 0
    if md.operation_state == state.FAILED:
        console.print(f"[red]FAILED[/] {escape(op.name)}: {escape(why_stopped(op))}")
        return 1
    console.print(f"[yellow]{state.Name(md.operation_state)}[/] {escape(op.name)}")
    return 1 if md.operation_state != state.SUSPENDED else 0


def _run_on(
    address: str,
    tree: behavior_tree_pb2.BehaviorTree,
    args: argparse.Namespace,
) -> tuple[int, str]:
    from executive_pb.intrinsic.executive import (
        executive_execution_mode_pb2,
        run_metadata_pb2,
    )
    from executive_pb.intrinsic.executive import executive_service_pb2 as pb

    from executive.client import STOPPED, ExecutiveClient, metadata_of, state_of

    state = run_metadata_pb2.RunMetadata.State
    resume = pb.ResumeOperationRequest
    answers = {"s": resume.STEP, "n": resume.NEXT, "c": resume.CONTINUE}
    sim_modes = dict(
        zip(
            SIM_MODE_NAMES,
            (
                executive_execution_mode_pb2.SIMULATION_MODE_REALITY,
                executive_execution_mode_pb2.SIMULATION_MODE_PREVIEW,
                executive_execution_mode_pb2.SIMULATION_MODE_FAST_PREVIEW,
            ),
            strict=True,
        )
    )
    with ExecutiveClient(address) as client:
        for existing in client.list():
            if state_of(existing) in STOPPED or state_of(existing) == state.ACCEPTED:
                if not args.quiet:
                    console.print(f"deleting the previous operation {escape(existing.name)}")
                client.delete(existing.name)
        op = client.create(tree)
        mode = executive_execution_mode_pb2.EXECUTION_MODE_STEP_WISE if args.step_wise else 0
        client.start(
            op.name,
            execution_mode=mode,
            scene_id=args.scene,
            simulation_mode=sim_modes[args.sim_mode],
        )
        # The tree as loaded (ids assigned), to tell a sim run by its skills.
        loaded = metadata_of(op).behavior_tree
        progress = None if args.quiet or not console.is_terminal else Progress(client, loaded)
        while True:
            op = _wait(client, op.name, args.timeout, progress)
            interactive = args.step_wise and state_of(op) == state.SUSPENDED
            if not (interactive and sys.stdin.isatty()):
                break
            describe_stop(op)
            answer = console.input(
                "[bold]s[/]tep, [bold]n[/]ext, [bold]c[/]ontinue, [bold]q[/]uit? "
            )
            choice = answer.strip().lower()[:1] or "s"
            if choice == "q":
                break
            client.resume(op.name, answers.get(choice, resume.STEP))
        if state_of(op) == state.SUSPENDED and not args.quiet:
            describe_stop(op)
        return _outcome(op), op.name


def _wait(
    client: ExecutiveClient, name: str, timeout: float, progress: Progress | None
) -> operations_pb2.Operation:
    """The operation once stopped; meanwhile, on a terminal, its progress redrawn in place."""
    if progress is None:
        return client.wait_stopped(name, timeout=timeout)
    from rich.live import Live

    with Live(
        progress.table(client.get(name)),
        console=console,
        transient=True,
        refresh_per_second=PROGRESS_HZ,
    ) as live:
        return client.wait_stopped(
            name,
            timeout=timeout,
            poll=1 / PROGRESS_HZ,
            on_poll=lambda o: live.update(progress.table(o)),
        )


def cmd_run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from executive.client import read_tree
    from executive.runtime import EmbeddedExecutive, ServeConfig

    tree = read_tree(args.tree)
    if args.server:
        if args.recording:
            raise SystemExit("--recording needs the log: run embedded (without --server)")
        code, _ = _run_on(args.server, tree, args)
        return code
    config = ServeConfig(db=Path(args.db), listen="127.0.0.1:0")
    with EmbeddedExecutive(config) as embedded:
        if not args.quiet:
            console.print(f"embedded executive on {embedded.address}, log {escape(args.db)}")
        code, name = _run_on(embedded.address, tree, args)
    if args.recording:
        from executive.cli.recording import cmd_recording

        cmd_recording(argparse.Namespace(operation=name, output=args.recording, db=args.db))
    return code
