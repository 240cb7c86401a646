VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test quick browser lint bench fuzz mutation clean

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

# the report's browser tests drive Debian's Chromium (tests/report/test_report_browser.py)
browser:
	@command -v chromium >/dev/null 2>&1 || { apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

test: $(STAMP) browser
	$(VENV)/bin/pytest -q

# everything not marked slow (engines, clusters, browsers and long runs are): the everyday loop
quick: $(STAMP)
	$(VENV)/bin/pytest -q -m "not slow"

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests tools bench
	$(VENV)/bin/mypy

bench: $(STAMP)
	$(PY) bench/load.py
	$(PY) bench/solve.py

fuzz: $(STAMP)
	$(PY) bench/fuzz.py --n 30 --instances easy-1,easy-2 --rlimit-mb 3072

# Mutation testing of the judge (validate/ and rules/, docs/validator.md "Mutation testing").
# Not part of `make test`: a fresh run takes about half an hour on two shared cores.
MUTATION_JOBS ?= 2

mutation: $(STAMP)
	rm -rf mutants
	$(VENV)/bin/mutmut run --max-children $(MUTATION_JOBS)
	$(PY) tools/mutation_report.py

clean:
	rm -rf $(VENV)
