# Two entry points for a newcomer: `make reproduce` and `make test`. Both create .venv/ with the pinned
# dependencies first (envs/requirements.txt), so a fresh machine needs only Python 3.11 and the registries.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CORES  ?= all
CONFIG ?=
CONFIGFLAG := $(if $(CONFIG),--configfile $(CONFIG),)
# One report per study, beside its results: results/report/<study>/report.html (the study the config names).
STUDY   = $(shell $(BIN)/python -c 'import functools, sys, yaml; from exomuscle.core.config import deep_merge, load_config; \
          print(load_config("config/config.yaml", functools.reduce(lambda o, f: deep_merge(o, yaml.safe_load(open(f)) or {}), \
          sys.argv[1:], {}))["study"])' $(CONFIG))
REPORT  = results/report/$(STUDY)/report.html

.PHONY: venv reproduce report test test-fast lint lock clean

venv: $(STAMP)

$(STAMP): envs/requirements.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip==24.3.1 setuptools==80.9.0
	$(BIN)/pip install --quiet -r envs/requirements.txt
	$(BIN)/pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/snakemake --profile workflow/profiles/default --cores $(CORES) $(CONFIGFLAG)
	$(BIN)/python -m exomuscle.core.checksums results > results/checksums.txt
	mkdir -p $(dir $(REPORT))
	$(BIN)/snakemake --profile workflow/profiles/default $(CONFIGFLAG) --report $(REPORT)

# The report alone, from the results already there (after `snakemake ocp` and the like; reproduce ends with it).
report: $(STAMP)
	mkdir -p $(dir $(REPORT))
	$(BIN)/snakemake --profile workflow/profiles/default $(CONFIGFLAG) --report $(REPORT)

test: $(STAMP)
	$(BIN)/python -m pytest

# The quick tier while editing: everything but the end-to-end checks marked slow (tests/README.md).
test-fast: $(STAMP)
	$(BIN)/python -m pytest -m "not slow"

lint: $(STAMP)
	$(BIN)/snakemake --lint

lock:
	rm -rf /tmp/exomuscle-lock && $(PYTHON) -m venv /tmp/exomuscle-lock
	/tmp/exomuscle-lock/bin/pip install --quiet ".[test]"
	/tmp/exomuscle-lock/bin/pip freeze --exclude exomuscle > envs/requirements.txt

clean:
	rm -rf results .snakemake
