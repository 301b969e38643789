"""Who may call what: the one table of RPC → the least role that may call it.

Roles are ordered: an admin may do what an operator may, an operator what a viewer may. Health
and reflection are open to everyone (a load balancer probes health without credentials).
"""

from __future__ import annotations

import enum


class Role(enum.IntEnum):
    NONE = 0  # authenticated, but given no role (e.g. a client certificate the file omits)
    VIEWER = 1
    OPERATOR = 2
    ADMIN = 3

    @property
    def label(self) -> str:
        return self.name.lower()

    @classmethod
    def named(cls, name: str) -> Role:
        try:
            return cls[name.upper()]
        except KeyError:
            known = ", ".join(r.label for r in cls if r is not cls.NONE)
            raise ValueError(f"unknown role {name!r} (known: {known})") from None


VIEWER, OPERATOR, ADMIN = Role.VIEWER, Role.OPERATOR, Role.ADMIN

_EXECUTIVE = "intrinsic_proto.executive.ExecutiveService"
_BLACKBOARD = "intrinsic_proto.executive.ExecutiveBlackboard"
_CATALOG = "executive.v1.SkillCatalog"
_WORLD = "executive.v1.World"
_AUDIT = "executive.v1.Audit"

_BY_SERVICE: dict[str, dict[str, Role]] = {
    _EXECUTIVE: {
        "ListOperations": VIEWER,
        "GetOperation": VIEWER,
        "GetOperationMetadata": VIEWER,
        "GetOperationView": VIEWER,
        "WaitOperation": VIEWER,
        "ListBreakpoints": VIEWER,
        "CreateOperation": OPERATOR,
        "StartOperation": OPERATOR,
        "SuspendOperation": OPERATOR,
        "ResumeOperation": OPERATOR,  # every mode: STEP, NEXT, CONTINUE
        "CancelOperation": OPERATOR,
        "CreateBreakpoint": OPERATOR,
        "DeleteBreakpoint": OPERATOR,
        "DeleteAllBreakpoints": OPERATOR,
        "SetNodeExecutionSettings": OPERATOR,
        "DeleteOperation": ADMIN,
        "ResetOperation": ADMIN,
        "ForceAbandonOperation": ADMIN,
    },
    _BLACKBOARD: {
        "GetBlackboardValue": VIEWER,
        "ListBlackboardValues": VIEWER,
        "ListBlackboardSnapshots": VIEWER,
        "UpdateBlackboardValue": ADMIN,
        "DeleteBlackboardValue": ADMIN,
        "CreateBlackboardSnapshot": ADMIN,
        "LoadBlackboardSnapshot": ADMIN,
        "DeleteBlackboardSnapshot": ADMIN,
    },
    _CATALOG: {"ListSkills": VIEWER, "GetSkill": VIEWER},
    _WORLD: {
        "GetWorld": VIEWER,
        "GetWorldSnapshot": VIEWER,
        "ListScenes": VIEWER,
        "ListResources": VIEWER,
        "SaveScene": ADMIN,
    },
    _AUDIT: {
        "StreamEvents": VIEWER,
        "ListRuns": VIEWER,
        "GetRunAt": VIEWER,
        "VerifyLog": VIEWER,
        "ForkRun": ADMIN,
    },
}

# "/package.Service/Method" (gRPC's method path) → the least role that may call it.
REQUIRED_ROLE: dict[str, Role] = {
    f"/{service}/{method}": role
    for service, methods in _BY_SERVICE.items()
    for method, role in methods.items()
}

OPEN_SERVICES = frozenset({"grpc.health.v1.Health", "grpc.reflection.v1alpha.ServerReflection"})


def is_open(method_path: str) -> bool:
    return method_path.split("/")[1] in OPEN_SERVICES if method_path.count("/") == 2 else False


def required_role(method_path: str) -> Role:
    """The role `method_path` needs; a method the table forgets is admin-only (fail closed)."""
    return REQUIRED_ROLE.get(method_path, Role.ADMIN)
