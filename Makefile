# Two set-up commands: `make demo` and `make test`. Both install what they need, and are
# quick on a second run (each install step leaves a stamp that the next run reuses).

PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint typecheck openmc-env bench clean

$(STAMP): pyproject.toml
	@$(PYTHON) -c "import ensurepip, venv" 2>/dev/null || (apt-get update -q && apt-get install -y -q python3-venv)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev,cad]'
	touch $@

openmc-env:
	bash scripts/make-openmc-env.sh

demo: $(STAMP)
	@mkdir -p demo-out
	$(BIN)/csgpt example pillar_block -o demo-out/pillar_block.py
	$(BIN)/csgpt check demo-out/pillar_block.py

lint: $(STAMP)
	$(BIN)/ruff check src tests bench
	$(BIN)/ruff format --check src tests bench

typecheck: $(STAMP)
	$(BIN)/mypy

test: $(STAMP) openmc-env lint typecheck
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python bench/check_speed.py

clean:
	rm -rf $(VENV) .venv-openmc demo-out .pytest_cache .mypy_cache .ruff_cache
