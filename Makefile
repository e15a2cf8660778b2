# vbs-gym: `make demo` sets up and runs the main job; `make test` sets up and runs every test.
#
# `make test` creates .venv (with $(PYTHON)) if it is missing, installs the test extras
# (versions pinned in pyproject.toml) with uv, builds and installs the package with maturin, then
# runs the lint, the Rust tests, a bounded fuzz run (30 s per target) and pytest. pytest needs no
# display (SDL's dummy video driver). Last, `test-rllib` runs the Ray RLlib tests in .venv-rllib.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
UV := $(VENV)/bin/uv
STAMP := $(VENV)/.installed

# pyo3 (the bindings crate, built by clippy and cargo test too) needs an interpreter at build time.
export PYO3_PYTHON := $(abspath $(PY))
export SDL_VIDEODRIVER ?= dummy
export SDL_AUDIODRIVER ?= dummy

.PHONY: test test-fast test-rust test-python lint stubtest demo bench bench-train venv develop clean fuzz-smoke test-rllib test-morl

test: develop lint stubtest test-rust fuzz-smoke test-python test-rllib test-morl

# The quick tiers (a few minutes on two cores after the build): the Rust tests and the Python
# tests not marked slow (training runs, the wheel build, rl-zoo3, the side venvs' suites are).
test-fast: develop stubtest test-rust
	$(PY) -m pytest tests -m "not slow"

$(PY):
	$(PYTHON) -m venv $(VENV)

# Install (or update) the test extras and the package when pyproject.toml changes. uv fetches
# and unpacks the wheels (torch and its CUDA libraries are ~3 GB) in parallel: ~20 s here against
# ~4 min for pip; pip is the fallback. The package itself is built once, by maturin develop.
$(STAMP): pyproject.toml | $(PY)
	$(PIP) install -q "uv==0.13.14" "maturin>=1.9,<2"
	$(UV) pip install -q --python $(PY) -r pyproject.toml --extra test \
		|| $(PIP) install -q ".[test]"
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --uv
	touch $@

venv: $(STAMP)

# Rebuild the extension in place (incremental) after any Rust or Python change.
develop: venv
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --skip-install

lint:
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings

# The compiled module's type stubs (bindings/python/vbs_gym/_core.pyi) against the module itself.
stubtest: develop
	cd bindings/python && MYPYPATH=. $(abspath $(PY)) -m mypy.stubtest vbs_gym._core

test-rust:
	cargo test --workspace

# The bounded fuzz run (env-core/fuzz/README.md): the seed corpus, then 30 s of mutations per target.
fuzz-smoke:
	FUZZ_SECONDS=30 cargo test --release -p env-core --test fuzz -- --nocapture

test-python: develop
	$(PY) -m pytest tests

# The Ray RLlib tests (tests/test_rllib.py) in a second venv: Ray 2.61's rllib extra pins
# gymnasium==1.2.2 while .venv tests with 1.4.0 (the two cannot share one environment). The
# package is not built again: a .pth file puts bindings/python, with the _core.abi3.so that
# `develop` built there, on .venv-rllib's path. torch is the test extra's pin (uv's cache has it).
RLLIB_VENV := .venv-rllib
RLLIB_PY := $(RLLIB_VENV)/bin/python
RLLIB_STAMP := $(RLLIB_VENV)/.installed
RLLIB_PINS := "ray[rllib]==2.61.0" "gymnasium==1.2.2" "torch==2.15.0" numpy pytest pyyaml

# A side venv (1: its folder, 2: its pins) that puts bindings/python, with the _core.abi3.so that
# `develop` built there, on its path by a .pth file instead of building the package again.
define side_venv
	test -x $(1)/bin/python || $(UV) venv -q $(1) --python $(PY)
	$(UV) pip install -q --python $(1)/bin/python $(2)
	echo "$(abspath bindings/python)" > "$$($(1)/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/vbs_gym_src.pth"
	touch $(1)/.installed
endef

$(RLLIB_STAMP): pyproject.toml | $(STAMP)
	$(call side_venv,$(RLLIB_VENV),$(RLLIB_PINS))

test-rllib: develop $(RLLIB_STAMP)
	$(RLLIB_PY) -m pytest tests/test_rllib.py -p no:cacheprovider

# The multi-objective tests (tests/test_morl.py: MO-Gymnasium's make, LinearReward and
# MORecordEpisodeStatistics, and a short morl-baselines CAPQL run) in a third venv: MO-Gymnasium
# depends on pygame-ce, which would overwrite .venv's pygame (the same package folder). The
# package is not built again (a .pth file, as for .venv-rllib). morl-baselines' pycddlib builds
# from source (gcc and CPython's headers). torch is the test extra's pin (uv's cache has it).
MORL_VENV := .venv-morl
MORL_PY := $(MORL_VENV)/bin/python
MORL_STAMP := $(MORL_VENV)/.installed
MORL_PINS := "mo-gymnasium==1.3.3" "morl-baselines==1.3.0" "gymnasium==1.4.0" "torch==2.15.0" numpy pytest pyyaml

$(MORL_STAMP): pyproject.toml | $(STAMP)
	$(call side_venv,$(MORL_VENV),$(MORL_PINS))

test-morl: develop $(MORL_STAMP)
	$(MORL_PY) -m pytest tests/test_morl.py -p no:cacheprovider

# The shipped policies (agents/policies/, see its README) against the classical front on the
# nominal and 10-60 m scenarios, the preference-conditioned ones at a grid of weights: a progress
# bar, then one screen of summary (each policy beside the classical points it is compared with,
# intervals, dominance, hypervolumes) and the paths of runs/demo/front.json and its plots.
demo: develop
	$(VENV)/bin/vbs-gym demo --out runs/demo

# The benchmark table (vbs-gym bench; about 1 minute after the setup): pure Rust, VectorEnv, SB3,
# SyncVectorEnv and NumPy at batch 1 to 16384, 1 and 2 threads; JSON in target/bench.json. The
# criterion benchmarks of the core alone: cargo bench -p env-core --bench batch_step (the
# stepper) and --bench stage_cost (the parts of one RK4 stage, per 32-lane block).
bench: develop
	$(VENV)/bin/vbs-gym bench --json target/bench.json

# Training throughput (vbs-gym bench-train; about 1 minute): SB3, SBX and torchrl PPO on
# ppo_mlp_estimate / torchrl_ppo_mlp, SB3 and SBX SAC and SBX CrossQ on sac_mlp, the same seed
# and one thread each, and the split of each run's time (environment, policy and wrappers,
# update). JSON in target/bench_train.json.
bench-train: develop
	$(VENV)/bin/vbs-gym bench-train --json target/bench_train.json

clean:
	cargo clean
	rm -rf $(VENV) .venv-rllib .venv-morl
