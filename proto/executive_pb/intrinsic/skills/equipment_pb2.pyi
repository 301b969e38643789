from executive_pb.intrinsic.skills import footprint_pb2 as _footprint_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class ResourceSelector(_message.Message):
    __slots__ = ("capability_names", "sharing_type")
    CAPABILITY_NAMES_FIELD_NUMBER: _ClassVar[int]
    SHARING_TYPE_FIELD_NUMBER: _ClassVar[int]
    capability_names: _containers.RepeatedScalarFieldContainer[str]
    sharing_type: _footprint_pb2.ResourceReservation.SharingType
    def __init__(self, capability_names: _Optional[_Iterable[str]] = ..., sharing_type: _Optional[_Union[_footprint_pb2.ResourceReservation.SharingType, str]] = ...) -> None: ...
