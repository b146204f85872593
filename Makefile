# The two commands of a fresh clone: `make run` (set up, then the main job) and
# `make test` (set up, then every test: Rust, then Python in the project's own
# .venv). `make setup` alone fetches MuJoCo; `make python` sets up .venv and
# installs the Python package into it.

CARGO ?= cargo
# Where `make install` puts bin/gaitlab, lib/libmujoco.so.3.17.0 and share/gaitlab.
PREFIX ?= $(HOME)/.local

.PHONY: setup run test lint bench install python

setup:
	bash scripts/setup.sh

run: setup
	$(CARGO) run --release -p gaitlab -- reproduce

test: setup
	$(CARGO) test --workspace
	bash scripts/python.sh test

lint: setup
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps --workspace

install: setup
	$(CARGO) build --release -p gaitlab
	bash scripts/install.sh "$(PREFIX)"

python: setup
	bash scripts/python.sh setup

bench: setup
	$(CARGO) bench --workspace
