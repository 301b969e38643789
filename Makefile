# The two commands of the README: `make demo` and `make test`. Both create .venv and install.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test check lint proto proto-check bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

demo: $(STAMP)
	rm -f demo.db demo.db-wal demo.db-shm
	$(VENV)/bin/executive run examples/hello.textproto --db demo.db
	$(VENV)/bin/executive log export --db demo.db -o demo-events.jsonl
	@echo "event log: demo.db ($$(wc -l < demo-events.jsonl) events exported to demo-events.jsonl)"

test: $(STAMP)
	$(PY) proto/generate.py --check
	$(PY) tests/contract/check_wire_contract.py --proto-root proto
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check eventstore bt skills executive tests bench

proto: $(STAMP)
	$(PY) proto/generate.py

bench: $(STAMP)
	$(PY) -m bench.append
	$(PY) -m bench.commands

clean:
	rm -rf $(VENV) demo.db* demo-events.jsonl .pytest_cache .ruff_cache
