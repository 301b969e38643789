# The two commands of the README: `make demo` and `make test`. Both create .venv and install.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test check lint proto proto-check bench clean browser

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev]"
	@# With PYTHONDONTWRITEBYTECODE set (as on these machines) Python never caches the
	@# project's bytecode: compile it once, so that each command starts without doing so.
	$(PY) -m compileall -q eventstore executive bt skills sim proto/executive_pb migrations > /dev/null
	touch $(STAMP)

demo: $(STAMP)
	rm -f demo.db demo.db-wal demo.db-shm
	$(VENV)/bin/executive run examples/pick_and_place.textproto --db demo.db --scene pick_and_place --recording demo.html
	$(VENV)/bin/executive log export --db demo.db -o demo-events.jsonl
	$(VENV)/bin/executive verify --db demo.db
	@echo "event log: demo.db ($$(wc -l < demo-events.jsonl) events exported to demo-events.jsonl); 3D recording: demo.html"

test: $(STAMP) browser
	$(PY) proto/generate.py --check
	$(PY) tests/contract/check_wire_contract.py --proto-root proto
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q

# Debian's chromium, for tests/sim/test_page.py (Playwright drives it; it never downloads one).
# Installed where this can (as root); elsewhere those tests skip and say why.
browser:
	@test -x /usr/bin/chromium || { [ "$$(id -u)" = 0 ] && apt-get update -qq && \
	  apt-get install -y -qq chromium; } || \
	  echo "no /usr/bin/chromium (install Debian's chromium as root): the 3D page tests skip"

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check eventstore bt skills executive tests bench

proto: $(STAMP)
	$(PY) proto/generate.py

bench: $(STAMP)
	$(PY) -m bench.append
	$(PY) -m bench.commands
	$(PY) -m bench.sim
	$(PY) -m bench.recovery

clean:
	rm -rf $(VENV) demo.db* demo-events.jsonl demo.html .pytest_cache .ruff_cache
