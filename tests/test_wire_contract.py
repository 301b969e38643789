"""The protos match the Intrinsic Executive wire contract exactly (0 errors from its checker)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHECKER = ROOT.parent / "shared" / "spec" / "check_wire_contract.py"


@pytest.mark.skipif(not CHECKER.exists(), reason="shared/spec is not beside the checkout")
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
    assert "26 methods checked" in last


def test_generated_code_is_current() -> None:
    out = subprocess.run(
        [sys.executable, str(ROOT / "proto" / "generate.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
