# Two entry points for a fresh Debian machine: `make demo` and `make test`.
# Both create .venv, make sure the Debian libraries are present, install tessera into it.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.tessera-installed

.PHONY: demo test system-demo system-test fuzz clean

demo: system-demo $(STAMP)
	$(VENV)/bin/tessera demo

test: system-test $(STAMP)
	$(PY) -m pytest

fuzz: system-test $(STAMP)
	$(PY) -m pip install -q -e '.[fuzz]'
	$(PY) -m tessera.fuzz --seconds $${FUZZ_SECONDS:-60}

system-demo:
	@bash scripts/system-deps.sh demo

system-test:
	@bash scripts/system-deps.sh test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

clean:
	rm -rf $(VENV) build *.egg-info
