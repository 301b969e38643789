"""Shared fixtures: a real executive on 127.0.0.1 with a real log: a SQLite file in tmp_path,
or, in tests marked ``both_backends``, also a PostgreSQL database of the test's own."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from executive_pb.intrinsic.executive import behavior_tree_pb2
from google.protobuf import duration_pb2, text_format, wrappers_pb2

from executive.client import ExecutiveClient
from executive.recovery import RecoveryPolicy
from executive.runtime import EmbeddedExecutive, ServeConfig
from tests import pg

BehaviorTree = behavior_tree_pb2.BehaviorTree


class Cell:
    """A running executive and a client for it; `restart()` kills nothing but the process
    state: it stops the server and starts a new one on the same log."""

    def __init__(
        self, db: Path | str, max_operations: int = 1, on_recovery: str = "suspend"
    ) -> None:
        self.db = db
        self.max_operations = max_operations
        self.on_recovery = on_recovery
        self.embedded = EmbeddedExecutive(self._config()).start()
        self.client = ExecutiveClient(self.embedded.address)

    def _config(self) -> ServeConfig:
        return ServeConfig(
            db=self.db,
            listen="127.0.0.1:0",
            max_operations=self.max_operations,
            test_skills=True,
            on_recovery=RecoveryPolicy(self.on_recovery),
        )

    @property
    def app(self):  # the application inside the server, for white-box checks
        return self.embedded._running.app  # type: ignore[union-attr]

    def restart(self) -> None:
        self.client.close()
        self.embedded.stop()
        self.embedded = EmbeddedExecutive(self._config()).start()
        self.client = ExecutiveClient(self.embedded.address)

    def close(self) -> None:
        self.client.close()
        self.embedded.stop()


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "both_backends: run the test on a SQLite log and on a PostgreSQL one"
    )


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    marked = metafunc.definition.get_closest_marker("both_backends") is not None
    if marked and "log_db" in metafunc.fixturenames:
        metafunc.parametrize("log_db", ["sqlite", "postgres"], indirect=True)


@pytest.fixture
def log_db(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Path | str]:
    """Where the test's executive keeps its log: a SQLite file, or (parametrised by
    ``both_backends``) the URL of a PostgreSQL database made for the test."""
    if getattr(request, "param", "sqlite") == "postgres":
        with pg.temporary_database() as url:
            yield url
    else:
        yield tmp_path / "executive.db"


@pytest.fixture
def cell(log_db: Path | str) -> Iterator[Cell]:
    c = Cell(log_db)
    yield c
    c.close()


def tree(text: str) -> BehaviorTree:
    """A BehaviorTree from text format."""
    return text_format.Parse(text, BehaviorTree())


def task(skill: str, *, params: str = "", name: str = "", extra: str = "") -> str:
    """Text of a task node calling `skill`, with parameters in text format."""
    p = f"parameters {{ {params} }}" if params else ""
    label = f'name: "{name}"' if name else ""
    return f'{{ {label} task {{ call_behavior {{ skill_id: "{skill}" {p} {extra} }} }} }}'


def wait(seconds: float, name: str = "") -> str:
    d = duration_pb2.Duration()
    d.FromNanoseconds(int(seconds * 1e9))
    return task(
        "executive.wait",
        name=name,
        params=(
            "[type.googleapis.com/google.protobuf.Duration] "
            f"{{ seconds: {d.seconds} nanos: {d.nanos} }}"
        ),
    )


def fail(title: str, name: str = "") -> str:
    assert '"' not in title
    return task(
        "executive.fail",
        name=name,
        params=f'[type.googleapis.com/google.protobuf.StringValue] {{ value: "{title}" }}',
    )


def log(text: str, *, name: str = "", into: str = "") -> str:
    extra = f'return_value_name: "{into}"' if into else ""
    return task(
        "executive.log",
        name=name,
        extra=extra,
        params=f'[type.googleapis.com/google.protobuf.StringValue] {{ value: "{text}" }}',
    )


NOOP = task("executive.noop")

__all__ = ["NOOP", "Cell", "fail", "log", "task", "tree", "wait", "wrappers_pb2"]
