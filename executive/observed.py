"""The store, with every committed append shown to observers (metrics, traces).

An observer sees an append only once it is durably committed, so what it counts or traces is
what the log holds. Everything but `append` is the store's own.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

from eventstore import NewEvent, Recorder

# (stream, the events appended, seconds the append took)
Observer = Callable[[str, Sequence[NewEvent], float], None]


class ObservedRecorder:
    def __init__(self, store: Recorder, observers: Sequence[Observer]) -> None:
        self._store = store
        self._observers = tuple(observers)

    async def append(self, stream: str, events: Sequence[NewEvent], *args: Any, **kw: Any) -> Any:
        began = time.perf_counter()
        result = await self._store.append(stream, events, *args, **kw)
        took = time.perf_counter() - began
        for observe in self._observers:
            observe(stream, events, took)
        return result

    def __getattr__(self, name: str) -> Any:
        return getattr(self._store, name)
