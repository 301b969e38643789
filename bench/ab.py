"""One benchmark on two revisions of the project, taking turns, in one run.

    python -m bench.ab BASE MODULE [ARGS...] [--rounds 3]

BASE (a commit, tag or branch) is checked out into a temporary git worktree and installed
there as the README says (`make` creates its .venv: the same pinned packages); MODULE (for
example `bench.commands`) then runs `--rounds` times on each side, alternating which goes
first. Each run's output is printed under its label; on a noisy machine compare the rounds,
not single figures.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(module: str, args: list[str], tree: Path | None) -> str:
    python = sys.executable if tree is None else str(tree / ".venv" / "bin" / "python")
    done = subprocess.run(
        [python, "-m", module, *args],
        cwd=tree or ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise SystemExit(f"{module} failed ({'base' if tree else 'head'}):\n{done.stderr}")
    return done.stdout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("base", help="the revision to compare with (commit, tag, branch)")
    parser.add_argument("module", help="the benchmark module, e.g. bench.commands")
    parser.add_argument("--rounds", type=int, default=3)
    known, rest = parser.parse_known_args()
    with tempfile.TemporaryDirectory(prefix="bench-ab-") as tmp:
        tree = Path(tmp) / "base"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), known.base],
            check=True,
            capture_output=True,
        )
        try:
            subprocess.run(
                ["make", "-C", str(tree), ".venv/.installed"], check=True, capture_output=True
            )
            for i in range(known.rounds):
                sides = [("head", None), (f"base {known.base}", tree)]
                for label, where in sides if i % 2 == 0 else sides[::-1]:
                    print(f"=== round {i + 1}: {label}", flush=True)
                    print(run(known.module, rest, where), flush=True)
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                check=False,
                capture_output=True,
            )


if __name__ == "__main__":
    main()
