"""One benchmark on two revisions of the project, taking turns, in one run.

    python -m bench.ab BASE MODULE [ARGS...] [--head REV] [--rounds 3]

BASE and HEAD (commits, tags or branches; HEAD by default the checked-out commit) are each
checked out into a temporary git worktree and installed there as the README says (`make`
creates its .venv: the same pinned packages), so the working tree can change meanwhile; MODULE
(for example `bench.commands`) then runs `--rounds` times on each side, alternating which goes
first. Each run's output is printed under its label; on a noisy machine compare the rounds,
not single figures.
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def checkout(rev: str, where: Path) -> Path:
    """`rev` in a worktree at `where`, installed in its own .venv."""
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(where), rev],
        check=True,
        capture_output=True,
    )
    subprocess.run(["make", "-C", str(where), ".venv/.installed"], check=True, capture_output=True)
    return where


def run(module: str, args: list[str], tree: Path) -> str:
    done = subprocess.run(
        [str(tree / ".venv" / "bin" / "python"), "-m", module, *args],
        cwd=tree,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise SystemExit(f"{module} failed in {tree}:\n{done.stderr}")
    return done.stdout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("base", help="the revision to compare with (commit, tag, branch)")
    parser.add_argument("module", help="the benchmark module, e.g. bench.commands")
    parser.add_argument("--head", default="HEAD", help="the revision measured against BASE")
    parser.add_argument("--rounds", type=int, default=3)
    known, rest = parser.parse_known_args()
    with tempfile.TemporaryDirectory(prefix="bench-ab-") as tmp:
        trees: list[Path] = []
        try:
            for rev, label in ((known.head, "head"), (known.base, "base")):
                trees.append(checkout(rev, Path(tmp) / label))
            sides = [(f"head {known.head}", trees[0]), (f"base {known.base}", trees[1])]
            for i in range(known.rounds):
                for label, where in sides if i % 2 == 0 else sides[::-1]:
                    print(f"=== round {i + 1}: {label}", flush=True)
                    print(run(known.module, rest, where), flush=True)
        finally:
            for where in trees:
                subprocess.run(
                    ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(where)],
                    check=False,
                    capture_output=True,
                )


if __name__ == "__main__":
    main()
