"""The trees the crash harness runs: no simulator, skills of a few tens of ms, every one of
them succeeds when run to the end, and each writes a blackboard that says how it ran."""

from __future__ import annotations

from executive_pb.intrinsic.executive import behavior_tree_pb2

from tests.conftest import fail, log, tree, wait
from tests.trees import branch, cel, data, loop, noop, par, retry, root, seq

BehaviorTree = behavior_tree_pb2.BehaviorTree


def _retry_until(counter: str, tries: int, log_key: str) -> str:
    """A retry whose child fails until its counter reaches `tries - 1` (the counter starts at
    0), recording every try in `log_key`."""
    attempt = seq(
        data(log_key, f"{log_key} + [{counter}]"),
        wait(0.02),
        branch(cel(f"{counter} < {tries - 1}"), fail("not yet"), noop("ok")),
    )
    return retry(attempt, max_tries=tries + 2, counter=counter)


# name -> tree text. The name goes into BehaviorTree.name so that an operation the harness
# created but never got the answer for (the kill came first) is still recognised.
TEXTS: dict[str, str] = {
    "sequence": root(
        seq(
            log("one", into="a"),
            wait(0.03),
            data("b", "a + '-two'"),
            wait(0.02),
            log("three", into="c"),
            data("abc", "a + b + c"),
        )
    ),
    "loop": root(
        seq(
            data("seen", "[]"),
            loop(
                seq(data("seen", "seen + [i]"), wait(0.03), log("tick", into="last")),
                max_times=6,
                counter="i",
            ),
            data("total", "size(seen)"),
        )
    ),
    "retry": root(seq(data("tries", "[]"), _retry_until("n", 3, "tries"), log("done", into="r"))),
    "parallel": root(
        seq(
            par(
                seq(wait(0.03), log("left", into="l")),
                seq(wait(0.05), log("right", into="r")),
                seq(data("m", "1 + 2"), wait(0.01)),
            ),
            data("lr", "l + r"),
        )
    ),
    "nested": root(
        seq(
            data("trace", "[]"),
            loop(
                seq(
                    data("trace", "trace + [j * 10]"),
                    par(wait(0.03), log("p", into="p")),
                    wait(0.02),
                ),
                max_times=4,
                counter="j",
            ),
        )
    ),
}

# Long enough (~1 s) to be running for certain when the test kills the server.
LONG = root(
    seq(
        data("count", "0"),
        loop(seq(data("count", "count + 1"), wait(0.03)), max_times=25, counter="i"),
    )
)
ALL_TEXTS = {**TEXTS, "long": LONG}


def build(name: str) -> BehaviorTree:
    t = tree(ALL_TEXTS[name])
    t.name = name
    return t
