"""Every message type an Any of the executive may hold, loaded into protobuf's default pool.

Trees carry skill parameters, events carry the requests of CommandRecorded, skill results and
blackboard values, all as Any; text_format and json_format find their types by name in the
default pool, which holds only the modules imported so far. Importing this module imports the
types the executive's services and skills use, for whoever prints or parses those messages (a
command-line client imports nothing else).
"""

from __future__ import annotations

from executive_pb.executive.v1 import audit_pb2, events_pb2, sim_pb2, skill_catalog_pb2
from executive_pb.intrinsic.executive import blackboard_service_pb2, executive_service_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import (
    duration_pb2,
    empty_pb2,
    struct_pb2,
    timestamp_pb2,
    wrappers_pb2,
)

__all__ = ["MODULES"]

MODULES = (
    audit_pb2,
    blackboard_service_pb2,
    duration_pb2,
    empty_pb2,
    events_pb2,
    executive_service_pb2,
    extended_status_pb2,
    operations_pb2,
    sim_pb2,
    skill_catalog_pb2,
    struct_pb2,
    timestamp_pb2,
    wrappers_pb2,
)
