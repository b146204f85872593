"""What the Python layer adds to a step: the same seeded episode stepped from
Python (``env.step``, Gymnasium's API) and inside Rust (``rollout``), and N
environments stepped by ``NaoVecEnv`` against one after another.

    PROFILE=release scripts/python.sh setup
    .venv/bin/python python/bench/step_overhead.py

Prints one JSON object.
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

import gaitlab

LIBRARY = Path(__file__).resolve().parents[1] / "tests" / "data" / "poses.toml"


def timed(f, repeats=5):
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def overhead(name, make, actions):
    steps = len(actions)
    env = make()

    def python_steps():
        env.reset(seed=0)
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()

    def rust_steps():
        env.reset(seed=0)
        done = 0
        while done < steps:
            done += env.unwrapped._env.rollout(actions[done:])[1]
            env.reset()

    py, rs = timed(python_steps), timed(rust_steps)
    return {
        "env": name,
        "steps": steps,
        "python_step_us": 1e6 * py / steps,
        "rust_step_us": 1e6 * rs / steps,
        "overhead_pct": 100.0 * (py - rs) / rs,
    }


def main():
    rows = [
        # One joint up and down again: never at a limit, so never masked.
        overhead("NaoPose-v1 (pose 1, paper)", lambda: gaitlab.NaoPoseEnv(pose=1), [0, 1] * 150),
        overhead(
            "NaoWalk-v1 (0.15 s)",
            lambda: gaitlab.NaoWalkEnv(poses=str(LIBRARY), action_time=0.15, training=False),
            [int(a) for a in np.random.default_rng(0).integers(0, 4, 600)],
        ),
    ]
    n, steps = 8, 100
    vec = gaitlab.make_vec("walk", num_envs=n, poses=LIBRARY, action_time=0.15, training=False)
    singles = [gaitlab.NaoWalkEnv(poses=str(LIBRARY), action_time=0.15, training=False) for _ in range(n)]
    acts = np.zeros(n, dtype=np.int64)

    def vec_steps():
        vec.reset(seed=0)
        for _ in range(steps):
            vec.step(acts)

    def one_by_one():
        for i, e in enumerate(singles):
            e.reset(seed=i)
        for _ in range(steps):
            for e in singles:
                _, _, te, tr, _ = e.step(0)
                if te or tr:
                    e.reset()

    v, s = timed(vec_steps, 3), timed(one_by_one, 3)
    print(json.dumps({
        "steps": rows,
        "vector": {"num_envs": n, "steps": steps, "vec_s": v, "one_by_one_s": s, "speedup": s / v},
    }, indent=2))


if __name__ == "__main__":
    sys.exit(main())
