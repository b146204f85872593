"""Stable-Baselines3's PPO as a client of ``gaitlab/NaoJointWalk-v2`` (``make
bench-python``): a short smoke that trains SB3's PPO (``MlpPolicy``) on the walk by
continuous control, through the Gymnasium registry and nothing else, and prints
the steps per second it ran at.

The episodes are the tiny preset's (``crates/gaitlab/tests/data/tiny_joint_walk.toml``:
2 s, 100 control steps), so that several end and restart within the budget. This
measures that SB3 runs on the environment's ``Box`` spaces, not how well it walks.

Prints one JSON object.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import gymnasium
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env
from stable_baselines3.common.monitor import Monitor

import gaitlab  # noqa: F401  (registers gaitlab/NaoJointWalk-v2)

TINY = Path(__file__).resolve().parents[2] / "crates" / "gaitlab" / "tests" / "data" / "tiny_joint_walk.toml"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--preset", default=str(TINY))
    parser.add_argument("--steps", type=int, default=2048, help="total_timesteps")
    parser.add_argument("--n-steps", type=int, default=256, help="PPO's n_steps (one environment)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    env = gymnasium.make("gaitlab/NaoJointWalk-v2", preset=args.preset)
    check_env(env.unwrapped)  # SB3's own checker
    env = Monitor(env)
    model = PPO("MlpPolicy", env, n_steps=args.n_steps, batch_size=64, seed=args.seed,
                device="cpu", verbose=0)
    started = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    wall = time.perf_counter() - started
    returns = env.get_episode_rewards()
    lengths = env.get_episode_lengths()
    action, _ = model.predict(env.reset(seed=args.seed)[0], deterministic=True)
    assert env.action_space.contains(action), action
    print(json.dumps({
        "env": "gaitlab/NaoJointWalk-v2",
        "rust_id": env.unwrapped.rust_id,
        "preset": args.preset,
        "observation_shape": list(env.observation_space.shape),
        "action_shape": list(env.action_space.shape),
        "learner": "Stable-Baselines3 PPO (MlpPolicy)",
        "n_steps": args.n_steps,
        "env_steps": int(model.num_timesteps),
        "episodes": len(returns),
        "mean_episode_length": float(np.mean(lengths)) if lengths else None,
        "mean_episode_return": float(np.mean(returns)) if returns else None,
        "wall_s": wall,
        "steps_per_s": model.num_timesteps / wall,
    }, indent=2))


if __name__ == "__main__":
    sys.exit(main())
