"""Domain errors of the executive, each with the gRPC code it answers with.

    ExecutiveError                      INTERNAL unless a subclass says otherwise
    ├── OperationNotFoundError          NOT_FOUND
    ├── WrongStateError                 FAILED_PRECONDITION, names current and required states
    ├── PreconditionError               FAILED_PRECONDITION, other reasons (one operation exists)
    ├── InvalidRequestError             INVALID_ARGUMENT, names the field or node
    ├── NotImplementedYetError          UNIMPLEMENTED (only for controls of a later issue)
    └── LogError                        a failure of the event log itself (`log_error` sorts them)
        ├── StoreUnavailableError       UNAVAILABLE: the log cannot be written (disk, I/O, closed)
        ├── StoreConflictError          ABORTED: an expected-version conflict; nothing written
        └── LogDamagedError             DATA_LOSS: the log cannot be read as written

`executive.service.errors` turns them into a `google.rpc.Status` with an ExtendedStatus detail.
"""

from __future__ import annotations

from collections.abc import Iterable

from executive_pb.intrinsic.executive import run_metadata_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.rpc import code_pb2

from eventstore import (
    ConcurrencyError,
    HeadMismatchError,
    SchemaTooNewError,
    StorageError,
    StoreClosedError,
)
from executive.codec import UndecodableEventError, UnknownEventTypeError

RunState = run_metadata_pb2.RunMetadata.State
ExtendedStatus = extended_status_pb2.ExtendedStatus

COMPONENT = "executive"

# ExtendedStatus codes within COMPONENT.
CODE_NOT_FOUND = 1
CODE_WRONG_STATE = 2
CODE_INVALID_TREE = 3
CODE_INVALID_REQUEST = 4
CODE_PRECONDITION = 5
CODE_UNIMPLEMENTED = 6
CODE_INTERNAL = 7
CODE_STORE_UNAVAILABLE = 8
CODE_STORE_CONFLICT = 9
CODE_LOG_DAMAGED = 10


class ExecutiveError(Exception):
    grpc_code: int = code_pb2.INTERNAL
    status_code: int = CODE_INTERNAL

    def __init__(self, message: str, *, status: ExtendedStatus | None = None) -> None:
        super().__init__(message)
        self.message = message
        self._status = status

    def extended_status(self) -> ExtendedStatus:
        if self._status is not None:
            return self._status
        status = ExtendedStatus(title=self.message, severity=ExtendedStatus.ERROR)
        status.status_code.component = COMPONENT
        status.status_code.code = self.status_code
        return status


class OperationNotFoundError(ExecutiveError):
    grpc_code = code_pb2.NOT_FOUND
    status_code = CODE_NOT_FOUND

    def __init__(self, name: str) -> None:
        super().__init__(f"operation {name!r} not found" if name else "operation name is empty")


def state_name(state: int) -> str:
    return RunState.Name(state)


class WrongStateError(ExecutiveError):
    grpc_code = code_pb2.FAILED_PRECONDITION
    status_code = CODE_WRONG_STATE

    def __init__(self, name: str, state: int, command: str, allowed: Iterable[int]) -> None:
        names = [state_name(s) for s in allowed]
        wanted = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]
        super().__init__(f"operation {name} is {state_name(state)}; {command} requires {wanted}")
        self.state = state


class PreconditionError(ExecutiveError):
    grpc_code = code_pb2.FAILED_PRECONDITION
    status_code = CODE_PRECONDITION


class InvalidRequestError(ExecutiveError):
    grpc_code = code_pb2.INVALID_ARGUMENT
    status_code = CODE_INVALID_REQUEST


class InvalidTreeError(InvalidRequestError):
    status_code = CODE_INVALID_TREE

    def __init__(self, message: str, *, tree_id: str, node_id: int | None) -> None:
        super().__init__(message)
        self.tree_id = tree_id
        self.node_id = node_id

    def extended_status(self) -> ExtendedStatus:
        status = super().extended_status()
        status.related_to.behavior_tree_node.tree_id = self.tree_id
        if self.node_id is not None:
            status.related_to.behavior_tree_node.node_id = self.node_id
        return status


class NotImplementedYetError(ExecutiveError):
    grpc_code = code_pb2.UNIMPLEMENTED
    status_code = CODE_UNIMPLEMENTED


class LogError(ExecutiveError):
    """The event log failed a command (not the command's fault)."""


class StoreUnavailableError(LogError):
    grpc_code = code_pb2.UNAVAILABLE
    status_code = CODE_STORE_UNAVAILABLE

    def __init__(self, cause: str) -> None:
        super().__init__(
            f"the event log cannot be written ({cause}); commands are refused until it can, "
            "and queries answer from what is committed"
        )


class StoreConflictError(LogError):
    grpc_code = code_pb2.ABORTED
    status_code = CODE_STORE_CONFLICT


class LogDamagedError(LogError):
    grpc_code = code_pb2.DATA_LOSS
    status_code = CODE_LOG_DAMAGED


def log_error(exc: BaseException) -> LogError | None:
    """The client-facing error for a failure of the event log, or None if `exc` is not one.

    A stopping or closed store, an I/O error or a full disk: UNAVAILABLE; an expected-version
    conflict: ABORTED; a log that cannot be read as written: DATA_LOSS.
    """
    if isinstance(exc, LogError):
        return exc
    if isinstance(exc, StoreClosedError):
        return StoreUnavailableError(f"the event log is closed: {exc}" if str(exc) else "closed")
    if isinstance(exc, StorageError):
        return StoreUnavailableError(str(exc))
    if isinstance(exc, ConcurrencyError):
        return StoreConflictError(f"the operation changed meanwhile: {exc}; try again")
    if isinstance(exc, UndecodableEventError | UnknownEventTypeError | HeadMismatchError):
        return LogDamagedError(f"the event log is damaged: {exc}")
    if isinstance(exc, SchemaTooNewError):
        return LogDamagedError(str(exc))
    return None
