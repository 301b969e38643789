"""`executive serve --log-format json`: one JSON object per log line, for log collectors.

Each line has `time` (ISO 8601, UTC), `level`, `logger` and `message`, the traceback as
`exception` when there is one, and whatever context the call gave in `extra=`
(`operation`, `tree_id`, `node_id`, `call_id`, `skill_id`, `principal`).
"""

from __future__ import annotations

import datetime as dt
import json
import logging

CONTEXT_KEYS = ("operation", "tree_id", "node_id", "call_id", "skill_id", "principal")


class JsonFormatter(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        line: dict[str, object] = {
            "time": dt.datetime.fromtimestamp(record.created, dt.UTC).isoformat(),
            "level": record.levelname,
            "logger": record.name,
            "message": record.getMessage(),
        }
        for key in CONTEXT_KEYS:
            if key in record.__dict__:
                line[key] = record.__dict__[key]
        if record.exc_info:
            line["exception"] = self.formatException(record.exc_info)
        return json.dumps(line, default=str)


def configure(log_format: str, level: int = logging.INFO) -> None:
    """Log to standard error, as text or JSON lines."""
    handler = logging.StreamHandler()
    if log_format == "json":
        handler.setFormatter(JsonFormatter())
    else:
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    logging.basicConfig(level=level, handlers=[handler], force=True)
