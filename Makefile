# keepaway: make install | test | run-3v2 | bench | soak
PY      ?= python3
VENV    := .venv
VPY     := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
EPISODES ?=
HOURS    ?=
DURATION ?= 1800
RULES    ?= 2005

.PHONY: install test run-3v2 bench soak clean

$(STAMP): pyproject.toml
	@$(PY) -c 'import sys; sys.exit(sys.version_info < (3, 11))' || \
	  { echo "keepaway needs Python 3.11 or newer; '$(PY)' is $$($(PY) -V 2>&1). Use make PY=python3.11 ..."; exit 1; }
	$(PY) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q -e '.[dev,plot,env,experiments]'
	touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(VPY) -m pytest tests

# rcssserver 9.4.5's rules (docs/rules-2005.md): closer to the paper's figures than 19's
run-3v2: $(STAMP)
	$(VPY) -m launch --keepers 3 --takers 2 --field 20 --rules $(RULES) \
	  $(if $(EPISODES),--episodes $(EPISODES)) $(if $(HOURS),--sim-hours $(HOURS))

bench: $(STAMP)
	@set -e; for b in bench/bench_*.py; do echo "== $$b"; $(VPY) $$b; done

soak: $(STAMP)
	$(VPY) -m tests.soak --duration $(DURATION)

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
