import datetime

from executive_pb.executive.v1 import events_pb2 as _events_pb2
from executive_pb.intrinsic.executive import blackboard_service_pb2 as _blackboard_service_pb2
from executive_pb.intrinsic.executive import run_metadata_pb2 as _run_metadata_pb2
from google.longrunning import operations_pb2 as _operations_pb2
from google.protobuf import any_pb2 as _any_pb2
from google.protobuf import timestamp_pb2 as _timestamp_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class OperationForked(_message.Message):
    __slots__ = ("source_operation", "source_seq", "source_version", "at")
    SOURCE_OPERATION_FIELD_NUMBER: _ClassVar[int]
    SOURCE_SEQ_FIELD_NUMBER: _ClassVar[int]
    SOURCE_VERSION_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    source_operation: str
    source_seq: int
    source_version: int
    at: _timestamp_pb2.Timestamp
    def __init__(self, source_operation: _Optional[str] = ..., source_seq: _Optional[int] = ..., source_version: _Optional[int] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class StreamEventsRequest(_message.Message):
    __slots__ = ("from_seq", "streams", "stream_prefix", "follow")
    FROM_SEQ_FIELD_NUMBER: _ClassVar[int]
    STREAMS_FIELD_NUMBER: _ClassVar[int]
    STREAM_PREFIX_FIELD_NUMBER: _ClassVar[int]
    FOLLOW_FIELD_NUMBER: _ClassVar[int]
    from_seq: int
    streams: _containers.RepeatedScalarFieldContainer[str]
    stream_prefix: str
    follow: bool
    def __init__(self, from_seq: _Optional[int] = ..., streams: _Optional[_Iterable[str]] = ..., stream_prefix: _Optional[str] = ..., follow: _Optional[bool] = ...) -> None: ...

class LoggedEvent(_message.Message):
    __slots__ = ("seq", "stream", "version", "type", "recorded_at", "data", "hash")
    SEQ_FIELD_NUMBER: _ClassVar[int]
    STREAM_FIELD_NUMBER: _ClassVar[int]
    VERSION_FIELD_NUMBER: _ClassVar[int]
    TYPE_FIELD_NUMBER: _ClassVar[int]
    RECORDED_AT_FIELD_NUMBER: _ClassVar[int]
    DATA_FIELD_NUMBER: _ClassVar[int]
    HASH_FIELD_NUMBER: _ClassVar[int]
    seq: int
    stream: str
    version: int
    type: str
    recorded_at: _timestamp_pb2.Timestamp
    data: _any_pb2.Any
    hash: bytes
    def __init__(self, seq: _Optional[int] = ..., stream: _Optional[str] = ..., version: _Optional[int] = ..., type: _Optional[str] = ..., recorded_at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., data: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., hash: _Optional[bytes] = ...) -> None: ...

class Run(_message.Message):
    __slots__ = ("name", "tree_name", "state", "deleted", "created_at", "start_time", "end_time", "created_by", "started_by", "first_seq", "last_seq", "events", "forked_from", "forked_at_seq", "deleted_at")
    NAME_FIELD_NUMBER: _ClassVar[int]
    TREE_NAME_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELD_NUMBER: _ClassVar[int]
    DELETED_FIELD_NUMBER: _ClassVar[int]
    CREATED_AT_FIELD_NUMBER: _ClassVar[int]
    START_TIME_FIELD_NUMBER: _ClassVar[int]
    END_TIME_FIELD_NUMBER: _ClassVar[int]
    CREATED_BY_FIELD_NUMBER: _ClassVar[int]
    STARTED_BY_FIELD_NUMBER: _ClassVar[int]
    FIRST_SEQ_FIELD_NUMBER: _ClassVar[int]
    LAST_SEQ_FIELD_NUMBER: _ClassVar[int]
    EVENTS_FIELD_NUMBER: _ClassVar[int]
    FORKED_FROM_FIELD_NUMBER: _ClassVar[int]
    FORKED_AT_SEQ_FIELD_NUMBER: _ClassVar[int]
    DELETED_AT_FIELD_NUMBER: _ClassVar[int]
    name: str
    tree_name: str
    state: _run_metadata_pb2.RunMetadata.State
    deleted: bool
    created_at: _timestamp_pb2.Timestamp
    start_time: _timestamp_pb2.Timestamp
    end_time: _timestamp_pb2.Timestamp
    created_by: _events_pb2.Actor
    started_by: _events_pb2.Actor
    first_seq: int
    last_seq: int
    events: int
    forked_from: str
    forked_at_seq: int
    deleted_at: _timestamp_pb2.Timestamp
    def __init__(self, name: _Optional[str] = ..., tree_name: _Optional[str] = ..., state: _Optional[_Union[_run_metadata_pb2.RunMetadata.State, str]] = ..., deleted: _Optional[bool] = ..., created_at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., start_time: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., end_time: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., created_by: _Optional[_Union[_events_pb2.Actor, _Mapping]] = ..., started_by: _Optional[_Union[_events_pb2.Actor, _Mapping]] = ..., first_seq: _Optional[int] = ..., last_seq: _Optional[int] = ..., events: _Optional[int] = ..., forked_from: _Optional[str] = ..., forked_at_seq: _Optional[int] = ..., deleted_at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class ListRunsRequest(_message.Message):
    __slots__ = ("states", "since", "until", "page_size", "page_token")
    STATES_FIELD_NUMBER: _ClassVar[int]
    SINCE_FIELD_NUMBER: _ClassVar[int]
    UNTIL_FIELD_NUMBER: _ClassVar[int]
    PAGE_SIZE_FIELD_NUMBER: _ClassVar[int]
    PAGE_TOKEN_FIELD_NUMBER: _ClassVar[int]
    states: _containers.RepeatedScalarFieldContainer[_run_metadata_pb2.RunMetadata.State]
    since: _timestamp_pb2.Timestamp
    until: _timestamp_pb2.Timestamp
    page_size: int
    page_token: str
    def __init__(self, states: _Optional[_Iterable[_Union[_run_metadata_pb2.RunMetadata.State, str]]] = ..., since: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., until: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., page_size: _Optional[int] = ..., page_token: _Optional[str] = ...) -> None: ...

class ListRunsResponse(_message.Message):
    __slots__ = ("runs", "next_page_token")
    RUNS_FIELD_NUMBER: _ClassVar[int]
    NEXT_PAGE_TOKEN_FIELD_NUMBER: _ClassVar[int]
    runs: _containers.RepeatedCompositeFieldContainer[Run]
    next_page_token: str
    def __init__(self, runs: _Optional[_Iterable[_Union[Run, _Mapping]]] = ..., next_page_token: _Optional[str] = ...) -> None: ...

class GetRunAtRequest(_message.Message):
    __slots__ = ("name", "seq")
    NAME_FIELD_NUMBER: _ClassVar[int]
    SEQ_FIELD_NUMBER: _ClassVar[int]
    name: str
    seq: int
    def __init__(self, name: _Optional[str] = ..., seq: _Optional[int] = ...) -> None: ...

class RunAt(_message.Message):
    __slots__ = ("name", "seq", "version", "metadata", "blackboard", "deleted", "recorded_at")
    NAME_FIELD_NUMBER: _ClassVar[int]
    SEQ_FIELD_NUMBER: _ClassVar[int]
    VERSION_FIELD_NUMBER: _ClassVar[int]
    METADATA_FIELD_NUMBER: _ClassVar[int]
    BLACKBOARD_FIELD_NUMBER: _ClassVar[int]
    DELETED_FIELD_NUMBER: _ClassVar[int]
    RECORDED_AT_FIELD_NUMBER: _ClassVar[int]
    name: str
    seq: int
    version: int
    metadata: _run_metadata_pb2.RunMetadata
    blackboard: _containers.RepeatedCompositeFieldContainer[_blackboard_service_pb2.BlackboardValue]
    deleted: bool
    recorded_at: _timestamp_pb2.Timestamp
    def __init__(self, name: _Optional[str] = ..., seq: _Optional[int] = ..., version: _Optional[int] = ..., metadata: _Optional[_Union[_run_metadata_pb2.RunMetadata, _Mapping]] = ..., blackboard: _Optional[_Iterable[_Union[_blackboard_service_pb2.BlackboardValue, _Mapping]]] = ..., deleted: _Optional[bool] = ..., recorded_at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class VerifyLogRequest(_message.Message):
    __slots__ = ("expect_head_seq", "expect_head_hash")
    EXPECT_HEAD_SEQ_FIELD_NUMBER: _ClassVar[int]
    EXPECT_HEAD_HASH_FIELD_NUMBER: _ClassVar[int]
    expect_head_seq: int
    expect_head_hash: bytes
    def __init__(self, expect_head_seq: _Optional[int] = ..., expect_head_hash: _Optional[bytes] = ...) -> None: ...

class VerifyLogResponse(_message.Message):
    __slots__ = ("ok", "events_checked", "head_seq", "head_hash", "first_bad_seq", "problem", "detail")
    OK_FIELD_NUMBER: _ClassVar[int]
    EVENTS_CHECKED_FIELD_NUMBER: _ClassVar[int]
    HEAD_SEQ_FIELD_NUMBER: _ClassVar[int]
    HEAD_HASH_FIELD_NUMBER: _ClassVar[int]
    FIRST_BAD_SEQ_FIELD_NUMBER: _ClassVar[int]
    PROBLEM_FIELD_NUMBER: _ClassVar[int]
    DETAIL_FIELD_NUMBER: _ClassVar[int]
    ok: bool
    events_checked: int
    head_seq: int
    head_hash: bytes
    first_bad_seq: int
    problem: str
    detail: str
    def __init__(self, ok: _Optional[bool] = ..., events_checked: _Optional[int] = ..., head_seq: _Optional[int] = ..., head_hash: _Optional[bytes] = ..., first_bad_seq: _Optional[int] = ..., problem: _Optional[str] = ..., detail: _Optional[str] = ...) -> None: ...

class ForkRunRequest(_message.Message):
    __slots__ = ("name", "seq")
    NAME_FIELD_NUMBER: _ClassVar[int]
    SEQ_FIELD_NUMBER: _ClassVar[int]
    name: str
    seq: int
    def __init__(self, name: _Optional[str] = ..., seq: _Optional[int] = ...) -> None: ...
