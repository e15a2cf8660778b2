# vbs-gym: `make demo` sets up and runs the main job; `make test` sets up and runs every test.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip

.PHONY: test test-rust lint demo bench venv develop clean

test: lint test-rust

lint:
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings

test-rust:
	cargo test --workspace

demo:
	cargo run --release -p env-core --example dive

bench:
	cargo bench -p env-core --bench batch_step

clean:
	cargo clean
	rm -rf $(VENV)
