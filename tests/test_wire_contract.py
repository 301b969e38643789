"""The protos match the Intrinsic Executive wire contract exactly (0 errors from its checker)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# A copy of the shared spec travels with the repository so a clean clone checks itself anywhere.
CONTRACT = ROOT / "tests" / "contract"
CHECKER = CONTRACT / "check_wire_contract.py"
SHARED_SPEC = ROOT.parent / "shared" / "spec"


@pytest.mark.skipif(not SHARED_SPEC.exists(), reason="shared/spec is not beside the checkout")
@pytest.mark.parametrize("name", ["check_wire_contract.py", "wire_contract.json", "lifecycle.md"])
def test_the_vendored_contract_is_the_shared_one(name: str) -> None:
    assert (CONTRACT / name).read_bytes() == (SHARED_SPEC / name).read_bytes()


def test_protos_match_the_wire_contract() -> None:
    out = subprocess.run(
        [sys.executable, str(CHECKER), "--proto-root", str(ROOT / "proto")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    last = out.stdout.strip().splitlines()[-1]
    assert out.returncode == 0, out.stdout + out.stderr
    assert last.endswith(" 0 errors"), last
    counts = json.loads((CONTRACT / "wire_contract.json").read_text())["counts"]
    assert f"{counts['messages']} messages, {counts['fields']} fields" in last, last
    assert f"{counts['methods']} methods checked" in last, last


def test_generated_code_is_current() -> None:
    out = subprocess.run(
        [sys.executable, str(ROOT / "proto" / "generate.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
