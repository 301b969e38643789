"""`executive world show|scenes|save NAME`: the simulated cell of a running executive."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from rich.markup import escape
from rich.text import Text

from executive.cli._common import DEFAULT_LISTEN, console

if TYPE_CHECKING:
    from executive_pb.executive.v1 import sim_pb2 as pb


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("world", help="show the simulated cell, list or save scenes")
    p.add_argument("action", choices=["show", "scenes", "save"])
    p.add_argument("name", nargs="?", help="save: the new scene's name")
    p.add_argument("--overwrite", action="store_true", help="save: replace an existing scene")
    p.add_argument("--server", default=DEFAULT_LISTEN)
    p.set_defaults(handler=cmd_world)


def cmd_world(args: argparse.Namespace) -> int:
    import grpc
    from executive_pb.executive.v1 import sim_pb2 as pb
    from executive_pb.executive.v1 import sim_pb2_grpc as pb_grpc
    from rich.table import Table

    with grpc.insecure_channel(args.server) as channel:
        stub = pb_grpc.WorldStub(channel)
        if args.action == "show":
            show(stub.GetWorld(pb.GetWorldRequest()))
        elif args.action == "scenes":
            table = Table("scene", "objects", "places")
            for scene in stub.ListScenes(pb.ListScenesRequest()).scenes:
                table.add_row(
                    Text(scene.name), Text(", ".join(scene.objects)), Text(", ".join(scene.places))
                )
            console.print(table)
        else:
            if not args.name:
                raise SystemExit("world save needs a scene name")
            saved = stub.SaveScene(pb.SaveSceneRequest(name=args.name, overwrite=args.overwrite))
            console.print(escape(f"saved scene {saved.scene.name!r} to {saved.path}"))
    return 0


def show(state: pb.WorldState) -> None:
    from executive_pb.executive.v1 import sim_pb2 as pb
    from rich.table import Table

    mode = pb.WorldMode.Name(state.mode).removeprefix("WORLD_MODE_")
    console.print(
        f"scene [bold]{escape(state.scene)}[/] in {mode}, "
        f"t = {state.time:.2f} s (tick {state.tick})"
    )
    g = state.gripper_pose.position
    console.print(
        f"gripper at ({g.x:.3f}, {g.y:.3f}, {g.z:.3f}), opening "
        f"{state.gripper_opening * 1000:.1f} mm, holding {escape(state.holding or 'nothing')}"
    )
    console.print("arm joints: " + " ".join(f"{q:+.3f}" for q in state.arm_positions))
    table = Table("object", "x", "y", "z", "yaw", "size", "mass", "held")
    for obj in state.objects:
        p = obj.pose.position
        table.add_row(
            Text(obj.name),
            f"{p.x:.3f}",
            f"{p.y:.3f}",
            f"{p.z:.3f}",
            f"{obj.yaw:+.3f}",
            f"{obj.size:.3f}",
            f"{obj.mass:g}",
            "yes" if obj.held else "",
        )
    console.print(table)
    if state.places:
        console.print(escape("places: " + ", ".join(state.places)))
