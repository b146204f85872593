# The two commands of a fresh clone: `make run` (set up, then the main job) and
# `make test` (set up, then every test). `make setup` alone fetches MuJoCo.

CARGO ?= cargo

.PHONY: setup run test lint bench

setup:
	bash scripts/setup.sh

run: setup
	$(CARGO) run --release -p gaitlab -- reproduce

test: setup
	$(CARGO) test --workspace

lint: setup
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps --workspace

bench: setup
	$(CARGO) bench --workspace
