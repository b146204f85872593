# The two commands of a fresh clone: `make run` (set up, then the main job) and
# `make test` (set up, then every test: Rust, the pages in headless Chromium, then
# Python in the project's own .venv). `make setup` alone fetches MuJoCo and bundles
# the replay viewer from the npm registry; `make python` sets up .venv and installs
# the Python package into it.

CARGO ?= cargo
# Where `make install` puts bin/gaitlab, lib/libmujoco.so.3.17.0 and share/gaitlab.
PREFIX ?= $(HOME)/.local

.PHONY: setup run test test-long lint bench bench-python install python

setup:
	bash scripts/setup.sh
	bash scripts/web.sh setup

run: setup
	$(CARGO) run --release -p gaitlab -- reproduce

test: setup
	$(CARGO) test --workspace
	bash scripts/web.sh test
	bash scripts/python.sh test

# The long checks, not part of `make test`: every test marked `#[ignore]`, in release:
# a whole `tuned` reproduction checked against its pinned poses, walkers and trial
# counts (15-25 minutes on 2 cores), PPO's learning checks against CleanRL's scores
# (Pendulum-v1, continuous CartPole) and the baseline's 30 trials of 1 m and 8 cm.
test-long: setup
	$(CARGO) test --release --workspace -- --ignored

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

# Python against Rust, Stable-Baselines3's DQN against gaitlab's, SB3's PPO as a
# client of NaoJointWalk-v2 and one PPO iteration of SB3's against gaitlab's, in their
# own .venv-bench (PyTorch is large; it stays out of `make test`).
bench-python: setup
	PROFILE=release bash scripts/python.sh setup
	test -x .venv-bench/bin/python || python3 -m venv .venv-bench
	.venv-bench/bin/python -m pip install --quiet --disable-pip-version-check -r python/requirements-bench.txt
	.venv-bench/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/wheels/gaitlab-*.whl
	.venv-bench/bin/python python/bench/step_overhead.py
	.venv-bench/bin/python python/bench/sb3_vs_gaitlab.py
	.venv-bench/bin/python python/bench/sb3_ppo_joint_walk.py
	.venv-bench/bin/python python/bench/sb3_vs_gaitlab_ppo.py
