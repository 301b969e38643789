"""How a stopping executive ends the calls that would otherwise never end on their own.

A followed StreamEvents runs until its client leaves. gRPC's own ``Server.stop(grace)``
waits out the grace for it and then cancels it, which the client reads as CANCELLED: a
code that says "you gave up", which clients do not retry. So before the server stops,
the executive reports NOT_SERVING on the health service and ends every live stream
with UNAVAILABLE, the code gRPC clients retry, naming the seq to resume from; a live
stream asked for after that is refused the same way.
"""

from __future__ import annotations

from grpc_health.v1 import health

from eventstore import Recorder

__all__ = ["Stopping"]


class Stopping:
    """Whether the executive has begun to stop, and the act of beginning."""

    def __init__(self, store: Recorder, health_servicer: health.aio.HealthServicer) -> None:
        self._store = store
        self._health = health_servicer
        self.begun = False

    async def begin(self) -> None:
        """Refuse new live streams, end the open ones, report NOT_SERVING."""
        self.begun = True
        self._store.end_subscriptions()
        await self._health.enter_graceful_shutdown()
