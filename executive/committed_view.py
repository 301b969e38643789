"""What readers see of an operation: its committed state, never a step still being decided.

The engine changes the tree state in place while it decides a step, before the step is
appended; views (GetOperation, blackboard reads, waits) render the state as of the last
commit instead, cached per stream version.
"""

from __future__ import annotations

import copy

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf import any_pb2

from executive.aggregate import OperationState
from executive.views import run_metadata

Blackboard = dict[str, dict[str, any_pb2.Any]]


class CommittedView:
    """The rendered view of one operation's committed state, kept per stream version."""

    def __init__(self) -> None:
        self._metadata: run_metadata_pb2.RunMetadata | None = None
        self._state: OperationState | None = None
        self._blackboard: Blackboard = {}
        self._version = -1

    def forget(self) -> None:
        """Render afresh next time (the state was replaced, not evolved)."""
        self._version = -1

    def metadata(
        self, s: OperationState, *, deciding: bool, summary: ev.OperationAtRest | None = None
    ) -> run_metadata_pb2.RunMetadata:
        """The RunMetadata of `s` as last committed; while a step is `deciding`, the one
        rendered before it. `summary`: an unfolded operation's view, as recorded."""
        if summary is not None and self._version != s.version:
            self._metadata = summary.metadata
            self._state = copy.copy(s)
            self._version = s.version
        elif not deciding and self._version != s.version:
            self._metadata = run_metadata(s)
            self._state = copy.copy(s)
            # Keep the blackboard as committed (values are replaced, never changed in place,
            # so copying the dicts suffices).
            self._blackboard = {scope: dict(values) for scope, values in s.run.blackboard.items()}
            self._version = s.version
        assert self._metadata is not None
        return self._metadata

    @property
    def state(self) -> OperationState:
        """The state the last `metadata()` rendered (a shallow copy: evolve replaces the
        fields views read, it does not change them in place)."""
        assert self._state is not None
        return self._state

    @property
    def blackboard(self) -> Blackboard:
        """The blackboard the last `metadata()` rendered, by scope."""
        return self._blackboard
