from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from typing import ClassVar as _ClassVar

DESCRIPTOR: _descriptor.FileDescriptor

class ExecutionMode(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    EXECUTION_MODE_UNSPECIFIED: _ClassVar[ExecutionMode]
    EXECUTION_MODE_NORMAL: _ClassVar[ExecutionMode]
    EXECUTION_MODE_STEP_WISE: _ClassVar[ExecutionMode]

class SimulationMode(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    SIMULATION_MODE_UNSPECIFIED: _ClassVar[SimulationMode]
    SIMULATION_MODE_REALITY: _ClassVar[SimulationMode]
    SIMULATION_MODE_PREVIEW: _ClassVar[SimulationMode]
    SIMULATION_MODE_DRAFT: _ClassVar[SimulationMode]
    SIMULATION_MODE_FAST_PREVIEW: _ClassVar[SimulationMode]
EXECUTION_MODE_UNSPECIFIED: ExecutionMode
EXECUTION_MODE_NORMAL: ExecutionMode
EXECUTION_MODE_STEP_WISE: ExecutionMode
SIMULATION_MODE_UNSPECIFIED: SimulationMode
SIMULATION_MODE_REALITY: SimulationMode
SIMULATION_MODE_PREVIEW: SimulationMode
SIMULATION_MODE_DRAFT: SimulationMode
SIMULATION_MODE_FAST_PREVIEW: SimulationMode
