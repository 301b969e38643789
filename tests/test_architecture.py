"""Imports point one way: the folder list is the architecture (see README)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
OURS = {"eventstore", "bt", "skills", "sim", "executive", "executive_pb", "migrations"}

# What each room may import of ours.
ALLOWED = {
    "eventstore": {"eventstore"},
    "migrations": {"migrations", "eventstore"},
    "bt": {"bt", "executive_pb"},
    "skills": {"skills", "executive_pb", "sim", "bt"},
    "sim": {"sim", "executive_pb"},
    "executive": OURS,
}
FORBIDDEN_THIRD_PARTY = {
    "bt": {"grpc", "sqlalchemy", "aiosqlite"},
    "eventstore": {"grpc", "google"},
    "sim": {"grpc", "sqlalchemy"},
}


def _imports(path: Path) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module.split(".")[0])
    return found


@pytest.mark.parametrize("room", sorted(ALLOWED))
def test_room_imports_only_what_it_may(room: str) -> None:
    wrong: list[str] = []
    for path in sorted((ROOT / room).rglob("*.py")):
        imported = _imports(path)
        for name in (imported & OURS) - ALLOWED[room]:
            wrong.append(f"{path.relative_to(ROOT)} imports {name}")
        for name in imported & FORBIDDEN_THIRD_PARTY.get(room, set()):
            wrong.append(f"{path.relative_to(ROOT)} imports {name}")
    assert not wrong, "\n".join(wrong)


def test_generated_code_claims_no_reserved_top_level_name() -> None:
    tops = {p.name for p in (ROOT / "proto").iterdir() if p.is_dir()}
    assert tops == {"executive_pb"}
    assert not (ROOT / "intrinsic").exists() and not (ROOT / "google").exists()
