VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test lint bench fuzz clean

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	touch $(STAMP)

RUN_INSTANCE ?= instances/medium-1
RUN_OUT ?= out/medium-1

run: $(STAMP)
	$(VENV)/bin/sacoplan solve $(RUN_INSTANCE) --planner builtin -o $(RUN_OUT)
	$(VENV)/bin/sacoplan validate $(RUN_INSTANCE) $(RUN_OUT)/plan.pddl --limit 20

test: $(STAMP)
	$(VENV)/bin/pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests tools bench

bench: $(STAMP)
	$(PY) bench/load.py
	$(PY) bench/solve.py

fuzz: $(STAMP)
	$(PY) bench/fuzz.py --n 30 --instances easy-1,easy-2 --rlimit-mb 3072

clean:
	rm -rf $(VENV)
