"""Drive the behavior-tree engine directly: no gRPC, no SQL, scripted skill outcomes.

`drive(tree)` runs a tree to its end the way the operation's step loop does (tick while
RUNNING, settle while SUSPENDING, the suspend and resume node transitions, tick with cancel
while CANCELING), answering every `SkillCallStarted` from a script instead of running a skill,
and returns the events in the order they were decided and folded. Suspensions (breakpoints,
debug nodes, step-wise) are resumed at once with CONTINUE, as an operator would.

The clock is the step number (`Timestamp(seconds=START + step)`), so the same tree and script
give the same events.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any as AnyType

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import any_pb2, duration_pb2, text_format, timestamp_pb2, wrappers_pb2
from google.protobuf.message import Message

from bt.cel import compile_expression
from bt.engine import Engine, TickOptions, resume_events, suspend_events
from bt.load import load_tree
from bt.model import BehaviorTree, NodeKey, TreeIndex
from bt.render import render_tree
from bt.state import NodeState, Outcome, TreeState, apply
from skills.base import skill_status
from skills.builtin import FAIL_REQUESTED, builtin_skills
from skills.registry import SkillRegistry

ExtendedStatus = extended_status_pb2.ExtendedStatus
RunMetadata = run_metadata_pb2.RunMetadata
START = 1_700_000_000  # seconds of the first step's timestamp
SECONDS_PER_STEP = 0.05  # how long an `executive.wait` of the builtin script takes per step


@dataclass(frozen=True, slots=True)
class Answer:
    """A scripted outcome of one skill call, folded `after` engine steps after it started."""

    outcome: int = Outcome.OUTCOME_SUCCEEDED
    result: Message | None = None
    status: ExtendedStatus | None = None
    after: int = 0
    # A skill that ignores cancellation: its outcome stands even after a cancel request.
    stubborn: bool = False

    @classmethod
    def succeed(cls, result: Message | None = None, *, after: int = 0) -> Answer:
        return cls(Outcome.OUTCOME_SUCCEEDED, result=result, after=after)

    @classmethod
    def fail(cls, title: str, *, after: int = 0) -> Answer:
        return cls(
            Outcome.OUTCOME_FAILED, status=skill_status(title, code=FAIL_REQUESTED), after=after
        )

    @classmethod
    def cancel(cls, *, after: int = 0) -> Answer:
        return cls(Outcome.OUTCOME_CANCELED, after=after)


Script = Callable[[ev.SkillCallStarted], Answer]


def builtin_script(started: ev.SkillCallStarted) -> Answer:
    """What the built-in skills (skills/builtin.py) answer, without running them."""
    if started.skill_id == "executive.fail":
        text = wrappers_pb2.StringValue()
        started.parameters.Unpack(text)
        return Answer.fail(text.value or "executive.fail")
    if started.skill_id == "executive.log":
        text = wrappers_pb2.StringValue()
        started.parameters.Unpack(text)
        return Answer.succeed(text)
    if started.skill_id == "executive.wait":
        duration = duration_pb2.Duration()
        started.parameters.Unpack(duration)
        seconds = duration.ToTimedelta().total_seconds()
        return Answer.succeed(after=round(seconds / SECONDS_PER_STEP))
    return Answer.succeed()


def by_node(answers: Mapping[str, Answer], index_of: Callable[[], TreeIndex]) -> Script:
    """Answer calls by the calling node's name, the builtin script for unnamed ones."""

    def script(started: ev.SkillCallStarted) -> Answer:
        name = index_of().info((started.tree_id, started.node_id)).node.name
        return answers[name] if name in answers else builtin_script(started)

    return script


class Phase(enum.Enum):
    """The operation states the step loop distinguishes (executive/operation.py `_step`)."""

    RUNNING = "RUNNING"
    SUSPENDING = "SUSPENDING"
    CANCELING = "CANCELING"
    SUCCEEDED = "SUCCEEDED"
    FAILED = "FAILED"
    CANCELED = "CANCELED"


_MOVING = (Phase.RUNNING, Phase.CANCELING)


class Stuck(AssertionError):
    """The tree neither finished nor waits for a skill: an engine bug."""


@dataclass
class Run:
    """A finished drive: the loaded tree, its folded state and every event, in order."""

    tree: BehaviorTree
    index: TreeIndex
    state: TreeState
    events: list[Message]
    outcome: Phase
    suspensions: list[ev.SuspendRequested] = field(default_factory=list)
    steps: int = 0

    @property
    def root(self) -> NodeKey:
        return self.index.root(self.index.process_tree_id)

    @property
    def error(self) -> ExtendedStatus:
        """The root's failure status (what the operation reports as its error)."""
        status = self.state.nodes[self.root].status
        assert self.outcome is Phase.FAILED and status is not None, self.outcome
        return status

    @property
    def md(self) -> RunMetadata:
        """The RunMetadata a client would see (tests/trees.py reads it)."""
        md = RunMetadata(operation_state=RunMetadata.State.Value(self.outcome.value))
        md.behavior_tree.CopyFrom(render_tree(self.tree, self.state))
        return md

    def blackboard(self) -> dict[str, any_pb2.Any]:
        return dict(self.state.scope())

    def transitions(self) -> dict[NodeKey, list[int]]:
        """Per node, the states it went through (from NodeStateChanged, in order)."""
        return node_transitions(self.events)


def node_transitions(events: list[Message]) -> dict[NodeKey, list[int]]:
    """Per node, the sequence of `to_state`s of its NodeStateChanged events."""
    out: dict[NodeKey, list[int]] = {}
    for event in events:
        if isinstance(event, ev.NodeStateChanged):
            out.setdefault((event.tree_id, event.node_id), []).append(event.to_state)
    return out


def load(tree: BehaviorTree | str, pbts: Sequence[BehaviorTree] = ()) -> BehaviorTree:
    """Validate and assign ids as CreateOperation does (tree ids numbered, not random);
    `pbts` are loaded parameterisable trees that task nodes may call by `description.id`."""
    message = text_format.Parse(tree, BehaviorTree()) if isinstance(tree, str) else tree
    counter = iter(range(1, 1_000_000))
    known = {t.description.id: t for t in pbts}
    return load_tree(
        message,
        skills=SkillRegistry(builtin_skills()),
        new_tree_id=lambda: f"t{next(counter)}",
        trees=known.get,
    )


def drive(
    tree: BehaviorTree | str,
    *,
    script: Script | Mapping[str, Answer] = builtin_script,
    cancel_at: int | None = None,
    step_wise: bool = False,
    max_steps: int = 10_000,
    after_step: Callable[[TreeIndex, TreeState, list[Message]], None] | None = None,
    pbts: Sequence[BehaviorTree] = (),
) -> Run:
    """Run `tree` (text format or message) to its end; see the module docstring.

    Args:
        script: answers each started call; a mapping answers by node name.
        cancel_at: the step at which the run is canceled (CancelOperation), if any.
        step_wise: suspend whenever a node finishes (each suspension is resumed at once).
        after_step: called after every step with the index, the live state and that step's
            events.
        pbts: loaded parameterisable trees the tree's task nodes may call.
    """
    loaded = load(tree, pbts)
    index = TreeIndex(loaded)
    answer = by_node(script, lambda: index) if isinstance(script, Mapping) else script
    driver = _Driver(index, TreeState.initial(index), answer, step_wise)
    for step in range(max_steps):
        if cancel_at is not None and step == cancel_at and driver.phase is Phase.RUNNING:
            driver.cancel()
        if driver.phase in (Phase.SUCCEEDED, Phase.FAILED, Phase.CANCELED):
            return Run(loaded, index, driver.state, driver.events, driver.phase,
                       driver.suspensions, step)  # fmt: skip
        first = len(driver.events)
        driver.step()
        if after_step is not None:
            after_step(index, driver.state, driver.events[first:])
    raise Stuck(f"the tree did not finish in {max_steps} steps")


@dataclass
class _Pending:
    started: ev.SkillCallStarted
    answer: Answer
    left: int


class _Driver:
    """The operation's step loop without the log: one `step()` per engine step."""

    def __init__(self, index: TreeIndex, state: TreeState, script: Script, step_wise: bool):
        self.index = index
        self.state = state
        self.script = script
        self.step_wise = step_wise
        self.root = index.root(index.process_tree_id)
        self.phase = Phase.RUNNING
        self.events: list[Message] = []
        self.suspensions: list[ev.SuspendRequested] = []
        self.calls: dict[str, _Pending] = {}
        self.clock = 0

    def emit(self, event: Message) -> None:
        apply(self.state, self.index, event)
        self.events.append(event)

    def now(self) -> timestamp_pb2.Timestamp:
        return timestamp_pb2.Timestamp(seconds=START + self.clock)

    def cancel(self) -> None:
        self.phase = Phase.CANCELING

    def step(self) -> None:
        self.clock += 1
        finished = self._answer_calls()
        opts = TickOptions(
            now=self.now(),
            allow_start=self.phase is Phase.RUNNING,
            cancel=self.phase is Phase.CANCELING,
            step_wise=self.step_wise,
        )
        engine = Engine(self.index, self.state)
        ticked = (
            engine.settle(opts) if self.phase is Phase.SUSPENDING else engine.tick(self.root, opts)
        )
        self.events.extend(ticked)
        for event in ticked:
            if isinstance(event, ev.SkillCallStarted):
                answer = self.script(event)
                self.calls[event.call_id] = _Pending(event, answer, answer.after)
            elif isinstance(event, ev.SkillCallCancelRequested):
                pending = self.calls[event.call_id]
                if not pending.answer.stubborn:
                    pending.answer = Answer.cancel()
                    pending.left = 0
        self._react(ticked)
        if not ticked and not finished and not self.calls and self.phase in _MOVING:
            raise Stuck(f"nothing moved in phase {self.phase}; root {self._root_state()}")

    def _root_state(self) -> str:
        return NodeState.State.Name(self.state.nodes[self.root].state)

    def _answer_calls(self) -> bool:
        """Fold the outcomes that are due (the skill returned); whether any was."""
        due = [p for p in self.calls.values() if p.left <= 0]
        for p in self.calls.values():
            p.left -= 1
        for p in due:
            del self.calls[p.started.call_id]
            finished = ev.SkillCallFinished(
                call_id=p.started.call_id, outcome=p.answer.outcome, at=self.now()
            )
            if p.answer.result is not None:
                finished.result.Pack(p.answer.result)
            if p.answer.status is not None:
                finished.status.CopyFrom(p.answer.status)
            self.emit(finished)
        return bool(due)

    def _react(self, ticked: list[Message]) -> None:
        """The operation-level part of `_step`: finish, or suspend and resume at once."""
        root = self.state.nodes[self.root].state
        if root == NodeState.SUCCEEDED:
            self.phase = Phase.SUCCEEDED
        elif root == NodeState.FAILED:
            self.phase = Phase.FAILED
        elif root == NodeState.CANCELED or (
            self.phase is Phase.CANCELING and root == NodeState.ACCEPTED
        ):
            self.phase = Phase.CANCELED
        elif self.phase is Phase.RUNNING:
            requests = [e for e in ticked if isinstance(e, ev.SuspendRequested)]
            if requests:
                self.suspensions.append(requests[0])
                self.phase = Phase.SUSPENDING
        if self.phase is Phase.SUSPENDING and not self.state.calls_in_flight():
            for event in suspend_events(self.state, self.now()):
                self.emit(event)
            for event in resume_events(self.state, self.now()):  # ResumeOperation(CONTINUE)
                self.emit(event)
            self.phase = Phase.RUNNING


# --- reading a run as tests/trees.py reads an operation --------------------------------------


def run(tree: BehaviorTree | str, **options: AnyType) -> tuple[Run, RunMetadata]:
    """`drive` the tree; (the run, the RunMetadata a client would see)."""
    done = drive(tree, **options)
    return done, done.md


def op_state(run: Run) -> str:
    """The operation state the run ended in ("SUCCEEDED", "FAILED", "CANCELED")."""
    return run.outcome.value


def error_status(run: Run) -> ExtendedStatus:
    """The ExtendedStatus the operation fails with: the root's."""
    return run.error


def blackboard(run: Run) -> dict[str, AnyType]:
    """The process blackboard as plain Python values (tests/trees.py `py`)."""
    from tests.trees import py

    return {key: py(value) for key, value in run.blackboard().items()}


def blackboard_value(run: Run, key: str) -> any_pb2.Any:
    return run.blackboard()[key]


def result(run: Run) -> AnyType:
    """The tree's return_value_expression over the final blackboard (what the operation
    returns when it succeeds), as a Python value."""
    from tests.trees import py

    assert run.outcome is Phase.SUCCEEDED, run.outcome
    expression = run.tree.return_value_expression
    assert expression, "the tree has no return_value_expression"
    return py(compile_expression(expression).evaluate_any(run.state.scope()))
