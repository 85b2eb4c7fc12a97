# tdsim make targets. Every target builds .venv from nothing if needed.
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: venv demo test campaign lint bench bench-teams teams teams-quick paper paper-quick sequential study study-medium study-quick clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	@command -v $(PY) >/dev/null 2>&1 || { echo "error: $(PY) not found (tdsim needs Python >= 3.11; set PY=...)"; exit 2; }
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,dask]'
	@touch $(STAMP)

demo: venv
	$(BIN)/tdsim run scenarios/quickstart.yaml
	$(BIN)/tdsim replay results/quickstart --trial 0 -o results/quickstart/replay.html

test: venv   # the suite runs on every core (pytest-xdist): about 2.5 minutes on 2 cores
	$(BIN)/python -m pytest -q -n auto

campaign: venv   # the full fuzz-and-fault campaign (1200 fuzzed scenario files, 31 injected faults); `make test` runs its quick form
	$(BIN)/python tests/tools/campaign.py

lint: venv
	$(BIN)/ruff check tdsim tests benchmarks
	$(BIN)/mypy

bench: venv
	$(BIN)/python benchmarks/bench_solver.py
	$(BIN)/python benchmarks/bench_kernels.py   # compiled kernels against the pure-Python path
	PYTHONPATH=. $(BIN)/python benchmarks/profile_engine.py   # where the engine's time goes, compiled path
	$(BIN)/python benchmarks/bench_engine.py
	$(BIN)/python benchmarks/bench_replay.py
	$(BIN)/python benchmarks/bench_envs.py
	$(BIN)/python benchmarks/bench_against.py   # this checkout's engine against the commit before the core reshaping

bench-teams: venv
	$(BIN)/python benchmarks/bench_teams.py

teams: venv   # the team study into results/teams/ (TEAMS.md, figures/); resumes if interrupted
	$(BIN)/tdsim teams --out results/teams

teams-quick: venv   # the same at reduced size (3 trials x 300), a few minutes
	$(BIN)/tdsim teams --out results/teams-quick --quick

paper: venv
	$(BIN)/tdsim paper --out results/paper

paper-quick: venv
	$(BIN)/tdsim paper --out results/paper-quick --quick

sequential: venv   # the sequential-arrivals paper's Fig. 5 against eq. 13 (about a minute)
	PYTHONPATH=. $(BIN)/python benchmarks/sequential_fig5.py

study: venv
	$(BIN)/tdsim study --out results/study

study-medium: venv   # a mid-size run (about 19 min here) between --quick and the full study
	$(BIN)/tdsim study --out results/study-medium --size medium

study-quick: venv
	$(BIN)/tdsim study --out results/study-quick --quick

clean:
	rm -rf $(VENV) build *.egg-info
