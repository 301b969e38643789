"""`executive run TREE`: load a tree, run it to the end with live progress, print the outcome."""

from __future__ import annotations

import argparse
import sys
from collections import Counter

from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    executive_execution_mode_pb2,
    run_metadata_pb2,
)
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from rich.live import Live
from rich.table import Table

from bt.model import TreeIndex
from executive.cli._common import DEFAULT_DB, console, describe_stop, log_location
from executive.client import STOPPED, ExecutiveClient, metadata_of, read_tree, state_of
from executive.runtime import EmbeddedExecutive, ServeConfig

S = run_metadata_pb2.RunMetadata.State
NodeState = behavior_tree_pb2.BehaviorTree.Node.State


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
        choices=["reality", "preview", "fast-preview"],
        default="reality",
        help="REALITY = contact physics; PREVIEW / FAST_PREVIEW = kinematic (default %(default)s)",
    )
    p.add_argument("--recording", help="sim runs: also write the run as a 3D HTML page here")
    p.set_defaults(handler=cmd_run)


def _progress(op: operations_pb2.Operation) -> Table:
    md = metadata_of(op)
    counts: Counter[str] = Counter()
    running: list[str] = []
    _walk_nodes(md.behavior_tree, counts, running)
    table = Table(show_header=False, box=None)
    table.add_row("operation", op.name)
    table.add_row("state", S.Name(md.operation_state))
    table.add_row("nodes", ", ".join(f"{k.lower()} {v}" for k, v in sorted(counts.items())))
    table.add_row("running", ", ".join(running[:6]) or "-")
    return table


def _walk_nodes(
    tree: behavior_tree_pb2.BehaviorTree, counts: Counter[str], running: list[str]
) -> None:
    for (_tree_id, node_id), info in TreeIndex(tree).nodes.items():
        state = NodeState.Name(info.node.state) if info.node.HasField("state") else "ACCEPTED"
        counts[state] += 1
        if info.node.state == NodeState.RUNNING and info.kind == "task":
            running.append(info.node.name or f"{info.node.task.call_behavior.skill_id}#{node_id}")


def _outcome(op: operations_pb2.Operation) -> int:
    state = state_of(op)
    md = metadata_of(op)
    seconds = md.execution_time.ToTimedelta().total_seconds()
    if state == S.SUCCEEDED:
        console.print(f"[green]SUCCEEDED[/] {op.name} in {seconds:.3f} s")
        return 0
    if state == S.FAILED:
        title = op.error.message
        for detail in op.error.details:
            status = extended_status_pb2.ExtendedStatus()
            if detail.Unpack(status):
                node = status.related_to.behavior_tree_node
                title = f"{status.title} (tree {node.tree_id}, node {node.node_id})"
        console.print(f"[red]FAILED[/] {op.name}: {title}")
        return 1
    console.print(f"[yellow]{S.Name(state)}[/] {op.name}")
    return 1 if state != S.SUSPENDED else 0


SIM_MODES = {
    "reality": executive_execution_mode_pb2.SIMULATION_MODE_REALITY,
    "preview": executive_execution_mode_pb2.SIMULATION_MODE_PREVIEW,
    "fast-preview": executive_execution_mode_pb2.SIMULATION_MODE_FAST_PREVIEW,
}


def _run_on(
    address: str,
    tree: behavior_tree_pb2.BehaviorTree,
    timeout: float,
    step_wise: bool = False,
    **start_options: object,
) -> tuple[int, str]:
    with ExecutiveClient(address) as client:
        for existing in client.list():
            if state_of(existing) in STOPPED or state_of(existing) == S.ACCEPTED:
                console.print(f"deleting the previous operation {existing.name}")
                client.delete(existing.name)
        op = client.create(tree)
        mode = executive_execution_mode_pb2.EXECUTION_MODE_STEP_WISE if step_wise else 0
        client.start(op.name, execution_mode=mode, **start_options)
        while True:
            op = _wait_with_progress(client, op.name, timeout)
            if not (step_wise and state_of(op) == S.SUSPENDED and sys.stdin.isatty()):
                break
            describe_stop(op)
            answer = console.input(
                "[bold]s[/]tep, [bold]n[/]ext, [bold]c[/]ontinue, [bold]q[/]uit? "
            )
            choice = answer.strip().lower()[:1] or "s"
            if choice == "q":
                break
            client.resume(op.name, _RESUME.get(choice, Resume.STEP))
        if state_of(op) == S.SUSPENDED:
            describe_stop(op)
        return _outcome(op), op.name


_RESUME = {
    "s": pb.ResumeOperationRequest.STEP,
    "n": pb.ResumeOperationRequest.NEXT,
    "c": pb.ResumeOperationRequest.CONTINUE,
}
Resume = pb.ResumeOperationRequest


def _wait_with_progress(
    client: ExecutiveClient, name: str, timeout: float
) -> operations_pb2.Operation:
    with Live(
        _progress(client.get(name)), console=console, transient=True, refresh_per_second=8
    ) as live:
        return client.wait_stopped(
            name, timeout=timeout, on_poll=lambda o: live.update(_progress(o))
        )


def cmd_run(args: argparse.Namespace) -> int:
    tree = read_tree(args.tree)
    if args.server:
        if args.recording:
            raise SystemExit("--recording needs the log: run embedded (without --server)")
        code, _ = _run_on(args.server, tree, args.timeout, args.step_wise, **_start_options(args))
        return code
    config = ServeConfig(db=log_location(args.db), listen="127.0.0.1:0")
    with EmbeddedExecutive(config) as embedded:
        console.print(f"embedded executive on {embedded.address}, log {args.db}")
        code, name = _run_on(
            embedded.address, tree, args.timeout, args.step_wise, **_start_options(args)
        )
    if args.recording:
        from executive.cli.recording import cmd_recording

        cmd_recording(argparse.Namespace(operation=name, output=args.recording, db=args.db))
    return code


def _start_options(args: argparse.Namespace) -> dict[str, object]:
    return {"scene_id": args.scene, "simulation_mode": SIM_MODES[args.sim_mode]}
