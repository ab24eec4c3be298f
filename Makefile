# mimic — the two commands a new user needs are `make demo` and `make test`.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed

.PHONY: setup demo test test-slow test-all bench lint clean recipe-recognizer recipe-recognizer-ablation recipe-segmenter

# Idempotent: the venv is rebuilt only when the project's dependency files change.
setup: $(STAMP)
$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -c constraints.txt -e '.[dev]'
	touch $(STAMP)

# The main job on the bundled defaults: the bundled demonstration video is perceived; a random
# workspace with objects the video never showed is sensed, planned and executed in the simulated
# cell; the report folder out/demo/ holds the pictures and the explanation.
demo: setup
	$(BIN)/mimic demo --out out/demo

test: setup
	$(BIN)/python -m pytest -n 2 -q

# The slow tests include `mimic eval --executor ray` on a local Ray instance: the cluster extra first.
test-slow: setup
	$(BIN)/pip install -q -c constraints.txt -e '.[dev,cluster]'
	$(BIN)/python -m pytest -q -m slow

test-all: test test-slow

bench: setup
	$(BIN)/python -m bench

# Full training recipes (not in CI): render a data set from a seed, train, evaluate on its test split.
# The data sets land in data/ (ignored by git); the weights replace the shipped ones in perception/models/.
DATA ?= data

recipe-recognizer: setup
	$(BIN)/mimic dataset demos --n 400 --seed 0 -o $(DATA)/demos --jobs 2 --fps 15
	$(BIN)/mimic train recognizer --data $(DATA)/demos -o $(DATA)/recognizer-stage1.pt --size 40x60 --channels 16,32,48,64 --clip 64 --batch 3 --lr 3e-3 --epochs 60 --patience 60 --max-minutes 24 --threads 1 --seed 1
	$(BIN)/mimic train recognizer --data $(DATA)/demos --init $(DATA)/recognizer-stage1.pt -o perception/models/recognizer.pt --clip 64 --batch 3 --lr 1e-3 --epochs 60 --patience 60 --max-minutes 7 --threads 1 --seed 1 --run-dir $(DATA)/demos/runs/recognizer-finetune
	$(BIN)/mimic perceive --evaluate $(DATA)/demos --split test --confusion bench/figures/recognizer_confusion.png --json > $(DATA)/recognizer-test.json

# The single-frame ablation (no frame differences), measured beside the shipped model.
recipe-recognizer-ablation: setup
	$(BIN)/mimic train recognizer --data $(DATA)/demos -o $(DATA)/recognizer-single-frame.pt --motion none --size 40x60 --channels 16,32,48,64 --clip 64 --batch 3 --lr 3e-3 --epochs 60 --patience 60 --max-minutes 24 --threads 1 --run-dir $(DATA)/demos/runs/recognizer-single-frame
	$(BIN)/mimic perceive --evaluate $(DATA)/demos --split test --model $(DATA)/recognizer-single-frame.pt --json > $(DATA)/recognizer-single-frame-test.json

# From scratch on the general scenes, the bottle-focused ones (bottles in their holders) and the
# ones aimed at the classes most confused (red block, apple, tomato, spoon, toy train), then a
# fine-tune at a lower rate, about two hours in all: the shipped model came from a longer chain of
# the same steps (its JSON says what it saw); the object margin is fitted at the end of each.
SEG_DATA = --data $(DATA)/scenes --data $(DATA)/scenes-bottles --data $(DATA)/scenes-similar --data $(DATA)/scenes-confused
recipe-segmenter: setup
	$(BIN)/mimic dataset scenes --n 2500 --seed 0 -o $(DATA)/scenes --jobs 2
	$(BIN)/mimic dataset scenes --n 800 --seed 100000 --focus black-bottle,blue-bottle -o $(DATA)/scenes-bottles --jobs 2
	$(BIN)/mimic dataset scenes --n 700 --seed 200000 --focus red-block,apple,tomato,spoon,toy-train,green-block -o $(DATA)/scenes-similar --jobs 2
	$(BIN)/mimic dataset scenes --n 500 --seed 300000 --focus toy-train,cucumber,pear,black-bottle,spoon,croissant,apple,red-block -o $(DATA)/scenes-confused --jobs 2
	$(BIN)/mimic train segmenter $(SEG_DATA) -o $(DATA)/segmenter-scratch.pt --epochs 30 --patience 8 --threads 1 --max-minutes 45
	$(BIN)/mimic train segmenter $(SEG_DATA) --init $(DATA)/segmenter-scratch.pt -o perception/models/segmenter.pt --lr 5e-4 --epochs 8 --patience 3 --max-minutes 40
	$(BIN)/mimic sense --evaluate $(DATA)/scenes --split test --json > $(DATA)/segmenter-test.json

lint: setup
	$(BIN)/ruff check .
	$(BIN)/mypy kb planner robot perception mimic

clean:
	rm -rf $(VENV) .mimic-cache
