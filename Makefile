# The two commands a fresh machine needs (both install what they use, idempotently):
#   make demo   the main job
#   make test   the whole test suite (what CI runs)
SHELL := /bin/bash
.DEFAULT_GOAL := help
VENV := .venv
PY := $(VENV)/bin/python

.PHONY: help setup setup-godot native demo test test-python test-rust test-godot lint bench

help:
	@echo "make demo         - set up and run the main job"
	@echo "make test         - set up and run every test suite (python, rust, godot)"
	@echo "make test-python  - pytest only"
	@echo "make test-rust    - cargo test of godot_project/native"
	@echo "make test-godot   - Godot install, native build, import, headless tests, screenshot"
	@echo "make native       - build the Rust GDExtension into godot_project/bin/"
	@echo "make lint         - ruff"
	@echo "make bench        - benchmarks (tools/bench)"

setup:
	@tools/setup.sh

# Godot 4.6.3 in a cached private root (cold ~1-3 min, warm ~0.1 s); the launcher is tools/godot4.
setup-godot:
	@tools/setup-godot.sh >/dev/null

# The Rust GDExtension (installs Rust if missing; target dir cached in MUYBRIDGE_CACHE).
native:
	@tools/build-native.sh

demo: setup setup-godot native
	$(VENV)/bin/muybridge seed --gait trot --out out/demo/trot.gait --plot out/demo/plots
	$(VENV)/bin/muybridge plot predictions --out out/demo/plots/predictions.png
	$(VENV)/bin/muybridge kgts run data/plans/table_10_2.toml --plot out/demo/kgts --trace out/demo/kgts/trace.jsonl
	$(VENV)/bin/muybridge adjusters score --plot out/demo/plots/adjusters.png
	$(VENV)/bin/muybridge export usd --out out/demo/horse_kgts.usda --plan data/plans/table_10_2.toml
	$(VENV)/bin/muybridge export gltf --out out/demo/horse.glb --plan data/plans/table_10_2.toml
	$(VENV)/bin/muybridge demo --out out/demo/optimise
	@echo "demo results: out/demo (seed gait, fit report, plots, KGTS footfalls and trace, adjusters, USD and glTF; GE optimisation of the trot in out/demo/optimise)"
	@echo "Godot project: tools/godot4 --editor --path godot_project  (or run it: tools/godot4 --path godot_project)"

# pytest runs last: tests/game/ play the Godot project, which test-godot installs and builds
test: setup lint test-rust test-godot test-python

lint: setup
	$(VENV)/bin/ruff check optimizer tests tools

test-python: setup
	$(PY) -m pytest -q

test-rust:
	@tools/test-rust.sh

test-godot: setup-godot native
	@tools/godot-test.sh

bench: setup setup-godot
	@for b in tools/bench/*.py; do echo "== $$b"; $(PY) $$b || exit 1; done
	@echo "== tools/bench/godot_runtime"; tools/bench/godot_runtime
