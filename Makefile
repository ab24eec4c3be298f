# mimic — the two commands a new user needs are `make demo` and `make test`.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed

.PHONY: setup demo test test-slow test-all bench lint clean recipe-recognizer recipe-segmenter

# Idempotent: the venv is rebuilt only when the project's dependency files change.
setup: $(STAMP)
$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -c constraints.txt -e '.[dev]'
	touch $(STAMP)

# The main job on the bundled defaults: corpus → knowledge base → plan → simulated UR5.
demo: setup
	$(BIN)/mimic kb build
	$(BIN)/mimic kb query pick --objects plastic-box,banana
	$(BIN)/mimic kb query place --objects plastic-box,banana --given banana
	$(BIN)/mimic plan --task pick-place --explain
	$(BIN)/mimic sim run --task pick-place --trials 3 --seed 0

test: setup
	$(BIN)/python -m pytest -n 2 -q

test-slow: setup
	$(BIN)/python -m pytest -q -m slow

test-all: test test-slow

bench: setup
	$(BIN)/python -m bench

# Full training recipes (not in CI): render a data set from a seed, train, evaluate on its test split.
# The data sets land in data/ (ignored by git); the weights replace the shipped ones in perception/models/.
DATA ?= data

recipe-recognizer: setup
	$(BIN)/mimic dataset demos --n 360 --seed 0 -o $(DATA)/demos --jobs 2 --fps 15
	$(BIN)/mimic train recognizer --data $(DATA)/demos -o perception/models/recognizer.pt

recipe-segmenter: setup
	$(BIN)/mimic dataset scenes --n 1500 --seed 0 -o $(DATA)/scenes --jobs 2
	$(BIN)/mimic train segmenter --data $(DATA)/scenes -o perception/models/segmenter.pt

lint: setup
	$(BIN)/ruff check .
	$(BIN)/mypy kb planner robot perception mimic

clean:
	rm -rf $(VENV) .mimic-cache
