"""`executive serve --log-format json`: every line of standard error is one JSON object."""

from __future__ import annotations

import json
import logging
import subprocess
import sys
from pathlib import Path

from executive.log_format import JsonFormatter


def test_serve_logs_json_lines(tmp_path: Path) -> None:
    db = tmp_path / "executive.db"
    command = [sys.executable, "-m", "executive.cli", "serve", "--no-sim", "--db", str(db),
               "--listen", "127.0.0.1:0", "--log-format", "json"]  # fmt: skip
    with subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as p:
        assert p.stdout is not None and p.stderr is not None
        assert "serving on" in p.stdout.readline()
        p.terminate()
        _, errors = p.communicate(timeout=30)
    lines = [json.loads(line) for line in errors.splitlines() if line.strip()]
    serving = [line for line in lines if line["message"].startswith("executive serving on")]
    assert len(serving) == 1 and serving[0]["logger"] == "executive"
    assert serving[0]["level"] == "INFO" and serving[0]["time"].endswith("+00:00")


def test_context_given_with_a_log_call_is_a_field() -> None:
    record = logging.LogRecord("executive.operation", logging.WARNING, __file__, 1,
                               "operation %s: step refused", ("op-1",), None)  # fmt: skip
    record.operation, record.node_id = "op-1", 3
    line = json.loads(JsonFormatter().format(record))
    assert line["message"] == "operation op-1: step refused"
    assert (line["operation"], line["node_id"], line["level"]) == ("op-1", 3, "WARNING")
    assert "call_id" not in line
