# tdsim make targets. Every target builds .venv from nothing if needed.
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# WORKERS=N: worker processes of every target that runs work (tdsim --workers, pytest -n); default: all cores
WORKERS ?=
ifneq ($(WORKERS),)
ifeq ($(shell echo '$(WORKERS)' | grep -Ex '[1-9][0-9]*'),)
$(error WORKERS=$(WORKERS): must be a whole number >= 1 (or unset: all cores))
endif
endif
W := $(if $(WORKERS),--workers $(WORKERS))

.PHONY: venv demo test campaign lint docs bench bench-teams teams teams-quick paper paper-quick sequential study study-medium study-quick rollout-grid rollout-grid-quick clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	@command -v $(PY) >/dev/null 2>&1 || { echo "error: $(PY) not found (tdsim needs Python >= 3.11; set PY=...)"; exit 2; }
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,dask]'
	@touch $(STAMP)

demo: venv
	$(BIN)/tdsim warm
	$(BIN)/tdsim run scenarios/quickstart.yaml $(W)
	$(BIN)/tdsim replay results/quickstart --trial 0 -o results/quickstart/replay.html

test: venv   # the suite runs on every core (pytest-xdist): about 2.5 minutes on 2 cores
	$(BIN)/python -m pytest -q -n $(or $(WORKERS),auto)

docs: venv   # the documentation site into site/ (strict: any warning fails the build)
	NO_MKDOCS_2_WARNING=1 $(BIN)/python -m mkdocs build --strict --site-dir site   # -m: this checkout's tdsim first

campaign: venv   # the full fuzz-and-fault campaign (1200 fuzzed scenario files, 31 injected faults); `make test` runs its quick form
	$(BIN)/python tests/tools/campaign.py

lint: venv
	$(BIN)/ruff check tdsim tests benchmarks
	$(BIN)/mypy

bench: venv   # every benchmark of the single-defender engine (python -m benchmarks lists them all)
	$(BIN)/python -m benchmarks all

bench-teams: venv
	$(BIN)/python -m benchmarks teams

teams: venv   # the team study into results/teams/ (TEAMS.md, figures/); resumes if interrupted
	$(BIN)/tdsim teams --out results/teams $(W)

teams-quick: venv   # the same at reduced size (3 trials x 300), a few minutes
	$(BIN)/tdsim teams --out results/teams-quick --quick $(W)

paper: venv
	$(BIN)/tdsim paper --out results/paper $(W)

paper-quick: venv
	$(BIN)/tdsim paper --out results/paper-quick --quick $(W)

sequential: venv   # the sequential-arrivals paper's Fig. 5 against eq. 13 (about a minute), a stage of `tdsim paper`
	$(BIN)/tdsim paper --stage sequential-fig5 --out results/paper

study: venv
	$(BIN)/tdsim study --out results/study $(W)

study-medium: venv   # a mid-size run (about 19 min here) between --quick and the full study
	$(BIN)/tdsim study --out results/study-medium --size medium $(W)

study-quick: venv
	$(BIN)/tdsim study --out results/study-quick --quick $(W)

rollout-grid: venv   # rollout against M x H x window end at T = 2, 4, 8 (20 trials x 300, paired with EB); 28 min wall (9.5 min CPU) here without its warned half, which doubles it
	$(BIN)/tdsim rollout-grid --full

rollout-grid-quick: venv   # the same sweep at a size of seconds (what the tests run)
	$(BIN)/tdsim rollout-grid --quick

clean:
	rm -rf $(VENV) build site *.egg-info
