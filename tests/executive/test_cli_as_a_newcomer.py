"""The command line tried as a new user would: odd names, short names, narrow terminals, a live
run on a terminal, the examples' own instructions. Subprocesses against a real server."""

from __future__ import annotations

import json
import os
import pty
import re
import shlex
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from executive_pb.intrinsic.executive import run_metadata_pb2

from executive.cli import COMMANDS, build_parser
from executive.client import ExecutiveClient, state_of
from tests.executive.test_audit_cli import ENV
from tests.executive.test_cli import ROOT, _serve, _stop

S = run_metadata_pb2.RunMetadata.State

# Names that are rich markup if printed unescaped: an empty style, a closing tag, a style.
ODD_TREE = """
name: "odd [/] tree"
root { name: "[bold]main[/]" sequence {
  children { name: "a[" task { call_behavior { skill_id: "executive.log" parameters {
    [type.googleapis.com/google.protobuf.StringValue] { value: "[red]said[/]" } }
    return_value_name: "greeting" } } }
  children { name: "[]b" task { call_behavior { skill_id: "executive.noop" } } }
  children { name: "[/]" task { call_behavior { skill_id: "executive.fail" parameters {
    [type.googleapis.com/google.protobuf.StringValue] { value: "[/]boom[" } } } } } } }
"""

WAITING_TREE = """
name: "[red]waiting[/]"
root { name: "[/]waits" loop { max_times: 200 do { name: "[/]wait" task { call_behavior {
  skill_id: "executive.wait" parameters {
    [type.googleapis.com/google.protobuf.Duration] { nanos: 200000000 } } } } } } }
"""

SHORT_WAIT_TREE = """
name: "short"
root { name: "main" sequence {
  children { name: "the long wait" task { call_behavior { skill_id: "executive.wait" parameters {
    [type.googleapis.com/google.protobuf.Duration] { seconds: 2 } } } } }
  children { name: "done" task { call_behavior { skill_id: "executive.noop" } } } } }
"""


@pytest.fixture
def server(tmp_path: Path) -> Iterator[str]:
    process, address = _serve(tmp_path, "--no-sim", "--max-operations", "2")
    try:
        yield address
    finally:
        _stop(process)


def executive(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """`tests.executive.test_cli.executive` on a wide terminal: no line of a table wraps."""
    return subprocess.run(
        [sys.executable, "-m", "executive.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
        env=ENV,
    )


def name_in(text: str, marker: str) -> str:
    """The operation name on the one line of `text` that shows `marker`."""
    lines = [line for line in text.splitlines() if marker in line]
    assert len(lines) == 1, text
    found = re.search(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}", lines[0])
    assert found, lines[0]
    return found.group(0)


def ran(*args: str, cwd: Path, code: int = 0) -> str:
    """stdout + stderr of a CLI run that ended with `code` and said nothing of markup."""
    done = executive(*args, cwd=cwd)
    both = done.stdout + done.stderr
    assert done.returncode == code, f"{args}: {both}"
    assert "Traceback" not in both and "MarkupError" not in both, both
    return both


def test_every_command_prints_bracketed_names_as_text(tmp_path: Path) -> None:
    (tmp_path / "odd.textproto").write_text(ODD_TREE)
    (tmp_path / "waiting.textproto").write_text(WAITING_TREE)
    process, address = _serve(tmp_path, "--no-sim", "--test-skills", "--max-operations", "2")
    db = str(tmp_path / "s.db")
    s = ("--server", address)

    def cli(*args: str, code: int = 0) -> str:
        return ran(*args, cwd=tmp_path, code=code)

    try:
        # Step through the odd tree: every control command prints its node names.
        stopped = cli("run", "odd.textproto", "--step-wise", *s)
        assert "SUSPENDED at a[ (" in stopped and "node 'a[' " in stopped
        name = name_in(cli("ops", "list", *s), "odd [/] tree")
        op = name[:8]
        assert "[bold]main[/] sequence" in cli("ops", "get", op, *s)
        assert "[/]" in cli("ops", "get", op, "--format", "textproto", *s)
        assert json.loads(executive("ops", "get", "--format", "json", *s, cwd=tmp_path).stdout)
        assert "a[ (" in cli("nodes", "ls", "--op", op, *s)
        assert "[]b (" in cli("nodes", "disable", "[]b", "--op", op, *s)
        assert "[]b (" in cli("nodes", "enable", "[]b", "--op", op, *s)
        assert "BEFORE [/] (" in cli("breakpoints", "add", "[/]", "--op", op, *s)
        assert "[/] (" in cli("breakpoints", "ls", "--op", op, *s)
        assert "[/] (" in cli("breakpoints", "rm", "[/]", "--op", op, *s)
        assert "every breakpoint removed" in cli("breakpoints", "rm", "all", "--op", op, *s)
        assert "SUSPENDED at []b (" in cli("ops", "step", op, *s)
        assert "SUSPENDED at [/] (" in cli("ops", "next", op, *s)  # [/] failed
        assert "FAILED" in cli("ops", "continue", op, *s)
        failed = cli("ops", "get", op, *s)
        assert "why: [/]boom[" in failed and "[/] task FAILED" in failed

        # The log commands, by file and by server.
        runs = cli("runs", *s)
        assert name in runs and "odd [/] tree" in runs
        assert cli("runs", "--db", db) == runs
        shown = cli("log", "show", op, *s)
        assert "[/]boom[" in shown and "a[ #" in shown
        assert "[/]boom[" in cli("log", "tail", "-n", "200", *s)
        assert "[red]said[/]" in cli("log", "export", "--db", db)
        assert "[red]said[/]" in cli("export", op, *s)
        replayed = cli("replay", op, "--at", "10", *s)  # the seq of the reported crash
        assert "operation " + name in replayed and "[bold]main[/]" in replayed
        at_end = cli("replay", op, "--db", db)
        assert "'[red]said[/]'" in at_end and "greeting" in at_end  # the blackboard table
        first_call = next(
            json.loads(line)["seq"]
            for line in cli("export", op, *s).splitlines()
            if json.loads(line)["type"] == "SkillCallStarted"
        )
        forked = cli("fork", op, "--at", str(first_call), *s)
        assert f"forked from {name}" in forked
        fork = forked.split(":")[0]
        assert "ok" in cli("verify", *s)

        # Suspend, resume, cancel, abandon (refused: the wait stops when told), reset, delete.
        cli("ops", "delete", op, *s)
        cli("ops", "delete", fork[:8], *s)
        cli("run", "waiting.textproto", "--timeout", "0.5", *s, code=1)  # still running
        wait = name_in(cli("ops", "list", *s), "[red]waiting[/]")[:8]
        assert "SUSPEND" in cli("ops", "suspend", wait, *s)
        with ExecutiveClient(address) as client:
            whole = client.list()[0].name
            client.wait_for(whole, lambda o: state_of(o) == S.SUSPENDED)
            timed_out = cli("ops", "resume", wait, "--timeout", "0.5", *s, code=1)
            assert "timed out" in timed_out and "RUNNING" in timed_out
            refused = cli("ops", "abandon", wait, *s, code=2)
            assert "FAILED_PRECONDITION" in refused
            assert "CANCEL" in cli("ops", "cancel", wait, *s)
            client.wait_stopped(whole)
        assert "ACCEPTED" in cli("ops", "reset", wait, *s)
        cli("ops", "delete", wait, *s)
    finally:
        _stop(process)
    # The commands that open the log file themselves (no server on it).
    rerun = cli("rerun", op, "--db", db)
    assert f"of {name}" in rerun and "identical" in rerun
    refused = cli("recording", op, "--db", db, "-o", str(tmp_path / "r.html"), code=2)
    assert f"FAILED_PRECONDITION: operation {name} has no simulated run" in refused
    names = re.search(r"\{([a-z,-]+)\}", cli("--help"))  # skill-server has a hyphen
    assert names is not None and len(names.group(1).split(",")) > len(COMMANDS)
    for command in names.group(1).split(","):
        cli(command, "--help")


def test_world_commands_print_scene_names_as_text(tmp_path: Path) -> None:
    process, address = _serve(tmp_path)  # with the simulated cell
    try:
        scenes = ran("world", "scenes", "--server", address, cwd=tmp_path)
        assert "pick_and_place" in scenes
        shown = ran("world", "show", "--server", address, cwd=tmp_path)
        assert "scene pick_and_place" in shown
        saved = ran("world", "save", "odd[1]", "--server", address, cwd=tmp_path, code=2)
        assert "odd[1]" in saved  # refused, and said as it was given
    finally:
        _stop(process)


def test_a_unique_prefix_names_an_operation_and_others_are_refused(
    tmp_path: Path, server: str
) -> None:
    from executive.client import read_tree

    s = ("--server", server)
    with ExecutiveClient(server) as client:
        names = []
        for _ in range(2):
            op = client.create(read_tree(ROOT / "examples" / "hello.textproto"))
            client.start(op.name)
            client.wait_stopped(op.name)
            names.append(op.name)
    # The shortest prefix of each that the other does not share.
    shared = next(i for i, (a, b) in enumerate(zip(*names, strict=True)) if a != b)
    short = [name[: shared + 1] for name in names]
    for name, prefix in zip(names, short, strict=True):
        assert ran("ops", "get", prefix, *s, cwd=tmp_path).startswith(f"{name}: SUCCEEDED")
        assert f"operation {name} after seq" in ran("replay", prefix, *s, cwd=tmp_path)
        assert name in ran("log", "show", prefix, *s, cwd=tmp_path)
        assert (
            name
            in json.loads(ran("export", prefix, "--format", "json", *s, cwd=tmp_path))["operation"]
        )
        assert "(hello:" in ran("nodes", "ls", "--op", prefix, *s, cwd=tmp_path)
    for command in (("ops", "get"), ("replay",), ("log", "show"), ("export",)):
        ambiguous = ran(*command, names[0][:shared], *s, cwd=tmp_path, code=2)
        assert "ambiguous" in ambiguous and all(name in ambiguous for name in names)
        unknown = ran(*command, "zz", *s, cwd=tmp_path, code=2)
        assert "NOT_FOUND" in unknown and "'zz'" in unknown
        assert all(name in unknown for name in names)  # the candidates
    ambiguous = ran("nodes", "ls", "--op", names[0][:shared], *s, cwd=tmp_path, code=2)
    assert "ambiguous" in ambiguous


def test_tables_show_whole_names_on_an_80_column_terminal(tmp_path: Path, server: str) -> None:
    from executive.client import read_tree

    with ExecutiveClient(server) as client:
        op = client.create(read_tree(ROOT / "examples" / "hello.textproto"))
        client.start(op.name)
        client.wait_stopped(op.name)
    env = {**os.environ, "COLUMNS": "80"}
    for command in (("runs",), ("ops", "list")):
        out = subprocess.run(
            [sys.executable, "-m", "executive.cli", *command, "--server", server],
            capture_output=True,
            text=True,
            env=env,
            timeout=60,
            check=True,
        ).stdout
        assert max(len(line) for line in out.splitlines()) <= 80
        assert op.name in out and "SUCCEEDED" in out, out


def _on_a_terminal(argv: list[str], cwd: Path) -> str:
    """What `argv` writes to a pseudo-terminal (80 x 24) until it exits."""
    leader, follower = pty.openpty()
    env = {**os.environ, "COLUMNS": "80", "LINES": "24", "TERM": "xterm"}
    child = subprocess.Popen(
        argv, stdin=follower, stdout=follower, stderr=follower, cwd=cwd, env=env
    )
    os.close(follower)
    chunks: list[bytes] = []
    deadline = time.monotonic() + 100
    while time.monotonic() < deadline:
        try:
            chunk = os.read(leader, 65536)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(leader)
    assert child.wait(timeout=30) == 0, b"".join(chunks).decode(errors="replace")
    return b"".join(chunks).decode(errors="replace")


def test_run_on_a_terminal_shows_the_running_node_and_the_time(tmp_path: Path, server: str) -> None:
    (tmp_path / "short.textproto").write_text(SHORT_WAIT_TREE)
    cli = [sys.executable, "-m", "executive.cli"]
    live = _on_a_terminal([*cli, "run", "short.textproto", "--server", server], tmp_path)
    assert "the long wait #" in live and "elapsed" in live, live
    assert re.search(r"elapsed\s+1\.\d s", live), live  # redrawn while it waits
    assert "SUCCEEDED" in live
    quiet = _on_a_terminal([*cli, "run", "short.textproto", "--server", server, "-q"], tmp_path)
    assert "elapsed" not in quiet and "deleting" not in quiet
    assert re.fullmatch(r"\s*SUCCEEDED [0-9a-f-]{36} in \d+\.\d+ s\s*", _plain(quiet)), quiet
    piped = executive("run", "short.textproto", "--server", server, cwd=tmp_path).stdout
    assert "elapsed" not in piped and "SUCCEEDED" in piped  # not a terminal: no progress


def test_a_sim_run_on_a_terminal_shows_simulated_time(tmp_path: Path) -> None:
    example = ROOT / "examples" / "pick_and_place.textproto"
    argv = [sys.executable, "-m", "executive.cli", "run", str(example), "--db", "sim.db"]
    live = _on_a_terminal([*argv, "--sim-mode", "fast-preview"], tmp_path)
    assert re.search(r"simulated\s+\d+\.\d\d s", live), live
    assert "SUCCEEDED" in live


def _plain(text: str) -> str:
    """Terminal output without its escape sequences (colours, cursor moves)."""
    return re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", text).replace("\r", "")


def test_each_example_says_how_to_run_it_and_that_command_parses() -> None:
    demo = (ROOT / "Makefile").read_text()
    for example in sorted((ROOT / "examples").glob("*.textproto")):
        header = [line for line in example.read_text().splitlines() if line.startswith("#")]
        runs = [line.removeprefix("# Run: ") for line in header if line.startswith("# Run: ")]
        assert len(runs) == 1, f"{example.name}: no '# Run:' line"
        words = shlex.split(runs[0].split(" (")[0])
        assert words[0] == "executive"
        args = build_parser().parse_args(words[1:])
        assert args.command == "run" and args.tree == f"examples/{example.name}"
        if args.scene:
            assert (ROOT / "sim" / "scenes" / f"{args.scene}.yaml").exists()
        if "make demo" in " ".join(header):
            assert f"executive run examples/{example.name}" in demo
        elif f"examples/{example.name}" in demo:
            pytest.fail(f"make demo runs {example.name}, which does not say so")


def test_parser_constants_agree_with_what_they_stand_for() -> None:
    """The command line writes a few names out so that building the parser imports nothing."""
    from executive_pb.intrinsic.executive import run_metadata_pb2

    from executive.cli import log_view, runs, serve
    from executive.recovery import RecoveryPolicy
    from executive.streams import stream_name

    assert tuple(run_metadata_pb2.RunMetadata.State.keys()[1:]) == runs.STATES
    assert tuple(policy.value for policy in RecoveryPolicy) == serve.RECOVERY_POLICIES
    assert log_view.OPERATION_STREAM.format("x") == stream_name("x")


def test_help_imports_no_grpc_protobuf_or_log() -> None:
    code = (
        "import sys; from executive.cli import build_parser; build_parser(); "
        "print(sorted(m for m in ('grpc', 'google.protobuf', 'sqlalchemy', 'alembic', 'pydrake')"
        " if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
