"""Every stream of the log the executive writes, by name, in one place.

operation-<name>       one operation's whole history (its commands and events)
executive              commands that concern no existing operation, and store outages
executive-closed       the streams of deleted operations (start-up skips them)
executive-at-rest      summaries of finished operations (start-up takes them unfolded)
blackboard-snapshots   the blackboard snapshots (ExecutiveBlackboard)
"""

from __future__ import annotations

OPERATION_PREFIX = "operation-"
# Commands that concern no existing operation, and facts about the log itself (outages).
EXECUTIVE_STREAM = "executive"
# Deleted operations' streams: start-up skips them, so its cost follows the operations that
# exist, not every event ever written. Written after the delete commits; a stream missing here
# (crash in between) is read and found deleted, which is only slower.
CLOSED_STREAM = "executive-closed"
# Summaries of finished operations, each valid while its stream is still at its version.
AT_REST_STREAM = "executive-at-rest"
SNAPSHOT_STREAM = "blackboard-snapshots"


def stream_name(operation: str) -> str:
    """The stream of the operation named `operation`."""
    return f"{OPERATION_PREFIX}{operation}"
