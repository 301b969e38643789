"""A writer process for the PostgreSQL order tests: appends to one log from outside.

    python tests/eventstore/pg_writer.py URL NAME TASKS APPENDS

opens its own store on URL, runs TASKS concurrent appenders of APPENDS appends each (to
its own streams with expected versions, and to the shared stream with ANY_VERSION), and
prints the ``[seq, stream, version]`` of every event it committed as one JSON list.
"""

from __future__ import annotations

import asyncio
import json
import random
import sys

from eventstore import ANY_VERSION, NewEvent
from migrations import open_postgres

SHARED = "shared"


async def write(url: str, name: str, tasks: int, appends: int) -> list[list[object]]:
    committed: list[list[object]] = []
    async with await open_postgres(url) as store:

        async def appender(index: int) -> None:
            stream, version = f"{name}-{index}", 0
            for n in range(appends):
                size = random.randint(1, 3)
                events = [
                    NewEvent("test.Order", f"{name} {index} {n} {k}".encode()) for k in range(size)
                ]
                if n % 4 == 3:
                    stored = await store.append(SHARED, events, ANY_VERSION)
                else:
                    stored = await store.append(stream, events, version)
                    version += size
                committed.extend([e.seq, e.stream, e.version] for e in stored)

        await asyncio.gather(*(appender(i) for i in range(tasks)))
    return committed


if __name__ == "__main__":
    url, name, tasks, appends = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    print(json.dumps(asyncio.run(write(url, name, tasks, appends))))
