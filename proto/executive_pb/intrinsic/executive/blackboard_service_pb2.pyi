import datetime

from executive_pb.intrinsic.status import extended_status_pb2 as _extended_status_pb2
from google.protobuf import any_pb2 as _any_pb2
from google.protobuf import empty_pb2 as _empty_pb2
from google.protobuf import timestamp_pb2 as _timestamp_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class BlackboardSnapshot(_message.Message):
    __slots__ = ("handle", "display_name", "save_time", "estimated_size_bytes", "snapshot_source")
    class SnapshotSource(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        SNAPSHOT_SOURCE_UNSPECIFIED: _ClassVar[BlackboardSnapshot.SnapshotSource]
        SNAPSHOT_SOURCE_USER: _ClassVar[BlackboardSnapshot.SnapshotSource]
        SNAPSHOT_SOURCE_AUTOMATIC: _ClassVar[BlackboardSnapshot.SnapshotSource]
    SNAPSHOT_SOURCE_UNSPECIFIED: BlackboardSnapshot.SnapshotSource
    SNAPSHOT_SOURCE_USER: BlackboardSnapshot.SnapshotSource
    SNAPSHOT_SOURCE_AUTOMATIC: BlackboardSnapshot.SnapshotSource
    HANDLE_FIELD_NUMBER: _ClassVar[int]
    DISPLAY_NAME_FIELD_NUMBER: _ClassVar[int]
    SAVE_TIME_FIELD_NUMBER: _ClassVar[int]
    ESTIMATED_SIZE_BYTES_FIELD_NUMBER: _ClassVar[int]
    SNAPSHOT_SOURCE_FIELD_NUMBER: _ClassVar[int]
    handle: str
    display_name: str
    save_time: _timestamp_pb2.Timestamp
    estimated_size_bytes: int
    snapshot_source: BlackboardSnapshot.SnapshotSource
    def __init__(self, handle: _Optional[str] = ..., display_name: _Optional[str] = ..., save_time: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., estimated_size_bytes: _Optional[int] = ..., snapshot_source: _Optional[_Union[BlackboardSnapshot.SnapshotSource, str]] = ...) -> None: ...

class BlackboardValue(_message.Message):
    __slots__ = ("key", "scope", "value", "operation_name")
    KEY_FIELD_NUMBER: _ClassVar[int]
    SCOPE_FIELD_NUMBER: _ClassVar[int]
    VALUE_FIELD_NUMBER: _ClassVar[int]
    OPERATION_NAME_FIELD_NUMBER: _ClassVar[int]
    key: str
    scope: str
    value: _any_pb2.Any
    operation_name: str
    def __init__(self, key: _Optional[str] = ..., scope: _Optional[str] = ..., value: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., operation_name: _Optional[str] = ...) -> None: ...

class CreateBlackboardSnapshotRequest(_message.Message):
    __slots__ = ("operation_name", "display_name", "snapshot_source")
    OPERATION_NAME_FIELD_NUMBER: _ClassVar[int]
    DISPLAY_NAME_FIELD_NUMBER: _ClassVar[int]
    SNAPSHOT_SOURCE_FIELD_NUMBER: _ClassVar[int]
    operation_name: str
    display_name: str
    snapshot_source: BlackboardSnapshot.SnapshotSource
    def __init__(self, operation_name: _Optional[str] = ..., display_name: _Optional[str] = ..., snapshot_source: _Optional[_Union[BlackboardSnapshot.SnapshotSource, str]] = ...) -> None: ...

class CreateBlackboardSnapshotResponse(_message.Message):
    __slots__ = ("snapshot",)
    SNAPSHOT_FIELD_NUMBER: _ClassVar[int]
    snapshot: BlackboardSnapshot
    def __init__(self, snapshot: _Optional[_Union[BlackboardSnapshot, _Mapping]] = ...) -> None: ...

class DeleteBlackboardSnapshotRequest(_message.Message):
    __slots__ = ("handle",)
    HANDLE_FIELD_NUMBER: _ClassVar[int]
    handle: str
    def __init__(self, handle: _Optional[str] = ...) -> None: ...

class DeleteBlackboardValueRequest(_message.Message):
    __slots__ = ("key", "scope", "operation_name")
    KEY_FIELD_NUMBER: _ClassVar[int]
    SCOPE_FIELD_NUMBER: _ClassVar[int]
    OPERATION_NAME_FIELD_NUMBER: _ClassVar[int]
    key: str
    scope: str
    operation_name: str
    def __init__(self, key: _Optional[str] = ..., scope: _Optional[str] = ..., operation_name: _Optional[str] = ...) -> None: ...

class GetBlackboardValueRequest(_message.Message):
    __slots__ = ("key", "scope", "operation_name")
    KEY_FIELD_NUMBER: _ClassVar[int]
    SCOPE_FIELD_NUMBER: _ClassVar[int]
    OPERATION_NAME_FIELD_NUMBER: _ClassVar[int]
    key: str
    scope: str
    operation_name: str
    def __init__(self, key: _Optional[str] = ..., scope: _Optional[str] = ..., operation_name: _Optional[str] = ...) -> None: ...

class ListBlackboardSnapshotsRequest(_message.Message):
    __slots__ = ("page_size", "page_token")
    PAGE_SIZE_FIELD_NUMBER: _ClassVar[int]
    PAGE_TOKEN_FIELD_NUMBER: _ClassVar[int]
    page_size: int
    page_token: str
    def __init__(self, page_size: _Optional[int] = ..., page_token: _Optional[str] = ...) -> None: ...

class ListBlackboardSnapshotsResponse(_message.Message):
    __slots__ = ("snapshots", "next_page_token")
    SNAPSHOTS_FIELD_NUMBER: _ClassVar[int]
    NEXT_PAGE_TOKEN_FIELD_NUMBER: _ClassVar[int]
    snapshots: _containers.RepeatedCompositeFieldContainer[BlackboardSnapshot]
    next_page_token: str
    def __init__(self, snapshots: _Optional[_Iterable[_Union[BlackboardSnapshot, _Mapping]]] = ..., next_page_token: _Optional[str] = ...) -> None: ...

class ListBlackboardValuesRequest(_message.Message):
    __slots__ = ("scope", "operation_name", "view")
    class View(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        DEFAULT: _ClassVar[ListBlackboardValuesRequest.View]
        FULL: _ClassVar[ListBlackboardValuesRequest.View]
        ANY_TYPEURL_ONLY: _ClassVar[ListBlackboardValuesRequest.View]
    DEFAULT: ListBlackboardValuesRequest.View
    FULL: ListBlackboardValuesRequest.View
    ANY_TYPEURL_ONLY: ListBlackboardValuesRequest.View
    SCOPE_FIELD_NUMBER: _ClassVar[int]
    OPERATION_NAME_FIELD_NUMBER: _ClassVar[int]
    VIEW_FIELD_NUMBER: _ClassVar[int]
    scope: str
    operation_name: str
    view: ListBlackboardValuesRequest.View
    def __init__(self, scope: _Optional[str] = ..., operation_name: _Optional[str] = ..., view: _Optional[_Union[ListBlackboardValuesRequest.View, str]] = ...) -> None: ...

class ListBlackboardValuesResponse(_message.Message):
    __slots__ = ("values",)
    VALUES_FIELD_NUMBER: _ClassVar[int]
    values: _containers.RepeatedCompositeFieldContainer[BlackboardValue]
    def __init__(self, values: _Optional[_Iterable[_Union[BlackboardValue, _Mapping]]] = ...) -> None: ...

class LoadBlackboardSnapshotRequest(_message.Message):
    __slots__ = ("operation_name", "handle", "integration_mode")
    class IntegrationMode(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        INTEGRATION_MODE_UNSPECIFIED: _ClassVar[LoadBlackboardSnapshotRequest.IntegrationMode]
        INTEGRATION_MODE_MERGE: _ClassVar[LoadBlackboardSnapshotRequest.IntegrationMode]
    INTEGRATION_MODE_UNSPECIFIED: LoadBlackboardSnapshotRequest.IntegrationMode
    INTEGRATION_MODE_MERGE: LoadBlackboardSnapshotRequest.IntegrationMode
    OPERATION_NAME_FIELD_NUMBER: _ClassVar[int]
    HANDLE_FIELD_NUMBER: _ClassVar[int]
    INTEGRATION_MODE_FIELD_NUMBER: _ClassVar[int]
    operation_name: str
    handle: str
    integration_mode: LoadBlackboardSnapshotRequest.IntegrationMode
    def __init__(self, operation_name: _Optional[str] = ..., handle: _Optional[str] = ..., integration_mode: _Optional[_Union[LoadBlackboardSnapshotRequest.IntegrationMode, str]] = ...) -> None: ...

class LoadBlackboardSnapshotResponse(_message.Message):
    __slots__ = ("diagnostics",)
    DIAGNOSTICS_FIELD_NUMBER: _ClassVar[int]
    diagnostics: _extended_status_pb2.ExtendedStatus
    def __init__(self, diagnostics: _Optional[_Union[_extended_status_pb2.ExtendedStatus, _Mapping]] = ...) -> None: ...

class UpdateBlackboardValueRequest(_message.Message):
    __slots__ = ("value",)
    VALUE_FIELD_NUMBER: _ClassVar[int]
    value: BlackboardValue
    def __init__(self, value: _Optional[_Union[BlackboardValue, _Mapping]] = ...) -> None: ...
