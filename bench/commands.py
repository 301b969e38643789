"""StartOperation / GetOperation latency over gRPC with 50 concurrent clients.

    python -m bench.commands [--clients 50] [--rounds 20] [--gets 2]

The executive runs as its own process (`executive serve`) on a fresh log; each client, in
each of `--rounds` rounds, creates its own operation (max-operations = clients), starts it
(timed), reads it with GetOperation `--gets` times (timed, each next to a health Check), waits
for it to end and deletes it: 50 clients x 20 rounds give 1,000 starts and 2,000 reads, so
each p99 rests on at least 1,000 samples. The baseline is the gRPC health Check on the same
server in the same run, so the figures read as a ratio to the cheapest possible call on this
machine.
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import tempfile
import time
from pathlib import Path

import grpc
from executive_pb.intrinsic.executive import behavior_tree_pb2
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import executive_service_pb2_grpc as pb_grpc
from google.longrunning import operations_pb2
from google.protobuf import text_format
from grpc_health.v1 import health_pb2, health_pb2_grpc
from rich.console import Console
from rich.table import Table

from bench.serve import ServeProcess

TREE = text_format.Parse(
    'name: "bench" root { sequence { '
    'children { task { call_behavior { skill_id: "executive.noop" } } } '
    'children { task { call_behavior { skill_id: "executive.wait" parameters { '
    "[type.googleapis.com/google.protobuf.Duration] { nanos: 200000000 } } } } } } }",
    behavior_tree_pb2.BehaviorTree(),
)


async def _client(
    address: str,
    rounds: int,
    gets: int,
    starts: list[float],
    reads: list[float],
    health: list[float],
) -> None:
    async with grpc.aio.insecure_channel(address) as channel:
        stub = pb_grpc.ExecutiveServiceStub(channel)
        checker = health_pb2_grpc.HealthStub(channel)
        for _ in range(rounds):
            op = await stub.CreateOperation(pb.CreateOperationRequest(behavior_tree=TREE))
            t0 = time.perf_counter()
            await stub.StartOperation(pb.StartOperationRequest(name=op.name))
            starts.append(time.perf_counter() - t0)
            for _ in range(gets):
                t0 = time.perf_counter()
                await stub.GetOperation(operations_pb2.GetOperationRequest(name=op.name))
                reads.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                await checker.Check(health_pb2.HealthCheckRequest())
                health.append(time.perf_counter() - t0)
            wait = operations_pb2.WaitOperationRequest(name=op.name)
            wait.timeout.FromSeconds(30)
            while not (await stub.WaitOperation(wait)).done:
                pass
            await stub.DeleteOperation(operations_pb2.DeleteOperationRequest(name=op.name))


def _pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] * 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--rounds", type=int, default=20)
    parser.add_argument("--gets", type=int, default=2, help="reads per round")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        server = ServeProcess(Path(tmp) / "b.db", max_operations=args.clients)
        address, _ = server.start()
        try:
            starts: list[float] = []
            reads: list[float] = []
            health: list[float] = []

            async def everyone() -> None:
                await asyncio.gather(
                    *(
                        _client(address, args.rounds, args.gets, starts, reads, health)
                        for _ in range(args.clients)
                    )
                )

            asyncio.run(everyone())
        finally:
            server.terminate()
    table = Table(title=f"gRPC latency, {args.clients} concurrent clients (ms)")
    for col in ("call", "n", "p50", "p99", "p50 / health p50"):
        table.add_column(col, justify="right")
    base = statistics.median(health) * 1000
    for label, values in (
        ("StartOperation", starts),
        ("GetOperation", reads),
        ("health Check (baseline)", health),
    ):
        table.add_row(
            label,
            str(len(values)),
            f"{_pct(values, 0.5):.2f}",
            f"{_pct(values, 0.99):.2f}",
            f"{_pct(values, 0.5) / base:.1f}x",
        )
    Console().print(table)


if __name__ == "__main__":
    main()
