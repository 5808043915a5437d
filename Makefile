# seewhy — two commands: `make demo` (set up + main job) and `make test` (set up + tests).
# Both are idempotent: the second run finds everything in place and reinstalls nothing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.seewhy-installed
KB     ?= sqlite:///seewhy.db

.PHONY: setup demo test lint bench clean

# constraints.txt holds the versions the suite last passed with; a registry that lacks one of
# them gets the newest release instead, with a warning, rather than no setup at all.
$(STAMP): pyproject.toml constraints.txt scripts/debian-deps.sh
	bash scripts/debian-deps.sh libusb-1.0-0 libgomp1
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q -c constraints.txt -e '.[test,postgres,bench]' \
	  || { echo "warning: the tested versions (constraints.txt) are not all available; installing the newest" >&2; \
	       $(BIN)/pip install -q -e '.[test,postgres,bench]'; }
	touch $(STAMP)

setup: $(STAMP)

demo: setup
	$(BIN)/seewhy demo --kb $(KB)

lint: setup
	$(BIN)/ruff check .

test: setup lint
	bash scripts/debian-deps.sh chromium postgresql
	$(BIN)/seewhy regress tests/regress/example.toml
	$(BIN)/pytest

bench: setup
	$(BIN)/python bench/kb.py --json bench/kb.json
	$(BIN)/python bench/reasoning.py --json bench/reasoning.json

clean:
	rm -rf $(VENV) seewhy.db seewhy.db-wal seewhy.db-shm
