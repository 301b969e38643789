"""What can go wrong in the simulated cell. Skills turn these into SkillErrors; `code` is
stable and goes into the ExtendedStatus."""

from __future__ import annotations


class SimError(Exception):
    """A world operation failed; `title` says why in one line."""

    code = 100

    def __init__(self, title: str, detail: str = "") -> None:
        super().__init__(title)
        self.title = title
        self.detail = detail


class UnknownObject(SimError):
    code = 101

    def __init__(self, name: str, known: list[str]) -> None:
        super().__init__(f"unknown object {name!r}", f"the scene has: {', '.join(known) or 'none'}")
        self.name = name


class UnknownPlace(SimError):
    code = 102

    def __init__(self, name: str, known: list[str]) -> None:
        super().__init__(f"unknown place {name!r}", f"the scene has: {', '.join(known) or 'none'}")
        self.name = name


class UnreachablePose(SimError):
    """Inverse kinematics found no joint positions for a gripper pose."""

    code = 103


class GraspMissed(SimError):
    """The gripper closed on nothing."""

    code = 104


class ObjectDropped(SimError):
    """The held object left the gripper during a motion."""

    code = 105


class NotHolding(SimError):
    """A place was asked for an object that is not in the gripper."""

    code = 106


class SnapshotMismatch(SimError):
    """A snapshot does not fit this world (another scene, mode or tick size)."""

    code = 107


class PlacementMissed(SimError):
    """The released object came to rest too far from its target."""

    code = 108
