"""Stable-Baselines3's DQN against gaitlab's own DQN on the same pose task, seed
and step budget, side by side in one run (``make bench-python``).

Both learn `NaoPose-v1` with the `paper` preset's DQN: a 165-120 tanh network,
RMSprop at 1e-3, gamma 0.9, a 60-transition replay of batches of 30, one update a
step from step 60, epsilon from 1 to 0 over 5 000 steps, no target network. Both
use one core. What cannot be the same:

- SB3's DQN trains on the Huber loss of the taken action, gaitlab's `paper` on the
  mean squared error over all actions (the paper's Keras fit);
- SB3's DQN has no action masks: an action the task masks (a joint at its limit)
  is a step that changes nothing, here (`HoldMasked`), where gaitlab never picks it;
- gaitlab checks its greedy policy every 100 steps as it learns, and stops at its
  first verified success. For the speed rows both run their whole budget without
  checks (gaitlab through a preset that checks only past the budget), and each
  greedy policy is tried once at the end; a third row is gaitlab as it runs by
  default, checks included, for its wall time to a verified pose.
- Steps per second count the steps that ran the simulation: SB3's masked no-op
  steps are counted apart.

Prints one JSON object and a markdown table.
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import gymnasium
import numpy as np
import torch
from stable_baselines3 import DQN

import gaitlab


class HoldMasked(gymnasium.Wrapper):
    """A masked action leaves everything as it is: the same observation, reward 0."""

    held = 0

    def reset(self, **kwargs):
        self._obs, self._info = self.env.reset(**kwargs)
        return self._obs, self._info

    def step(self, action):
        if not self._info["action_mask"][int(action)]:
            self.held += 1
            return self._obs, 0.0, False, False, self._info
        self._obs, reward, terminated, truncated, self._info = self.env.step(action)
        return self._obs, reward, terminated, truncated, self._info


def greedy_reaches(model, env, max_steps=200, seed=0):
    obs, info = env.reset(seed=seed)
    for _ in range(max_steps):
        q = model.q_net(torch.as_tensor(obs[None])).detach().numpy()[0]
        q[~info["action_mask"]] = -np.inf
        obs, reward, terminated, truncated, info = env.step(int(np.argmax(q)))
        if terminated or truncated:
            return bool(info["reward_terms"]["goal"] > 0)
    return False


def sb3(pose, steps, seed):
    torch.set_num_threads(1)
    env = HoldMasked(gaitlab.NaoPoseEnv(pose=pose, preset="paper"))
    model = DQN(
        "MlpPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=60,
        learning_starts=60,
        batch_size=30,
        gamma=0.9,
        train_freq=1,
        gradient_steps=1,
        target_update_interval=1,
        exploration_initial_eps=1.0,
        exploration_final_eps=0.0,
        exploration_fraction=min(1.0, 5000 / steps),
        policy_kwargs={
            "net_arch": [165, 120],
            "activation_fn": torch.nn.Tanh,
            "optimizer_class": torch.optim.RMSprop,
            "optimizer_kwargs": {"alpha": 0.9, "eps": 1e-7},
        },
        seed=seed,
        device="cpu",
        verbose=0,
    )
    started = time.perf_counter()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - started
    found = greedy_reaches(model, gaitlab.NaoPoseEnv(pose=pose, preset="paper"))
    real = steps - env.held
    return {"learner": "Stable-Baselines3 DQN", "env_steps": real, "masked_no_ops": env.held,
            "wall_s": wall, "steps_per_s": real / wall, "found": found}


def ours(pose, steps, seed, checks):
    with tempfile.TemporaryDirectory() as out:
        preset = "paper"
        if not checks:
            preset = f"{out}/no-checks.toml"
            Path(preset).write_text(
                f'extends = "paper"\n[pose_learning]\neval_every_steps = {steps + 1}\n'
            )
        done = subprocess.run(
            [str(gaitlab.cli_path()), "poses", "learn", "--preset", preset, "--pose", str(pose),
             "--steps", str(steps), "--seed", str(seed), "--out", out + "/run", "--json"],
            capture_output=True, text=True, check=True,
        )
        run = Path(out) / "run"
        s = json.loads(done.stdout)
        found = s["poses"][0]["found"]
        if not checks:
            # The greedy policy once at the end, as for SB3.
            net = gaitlab.Network(str(next(run.glob("pose-*/q_network.safetensors"))))
            found = greedy_reaches(_Q(net), gaitlab.NaoPoseEnv(pose=pose, preset="paper"))
    p = s["poses"][0]
    name = "gaitlab DQN" + (", with its greedy checks" if checks else "")
    return {"learner": name, "env_steps": s["env_steps"], "wall_s": s["pose_run_seconds"],
            "steps_per_s": s["env_steps"] / s["pose_run_seconds"], "found": found,
            "found_at_step": p["iterations"] if checks and p["found"] else None}


class _Q:
    """gaitlab's network behind the q_net interface greedy_reaches reads."""

    def __init__(self, net):
        self.q_net = lambda x: torch.as_tensor(net.predict(x.numpy()))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pose", type=int, default=12)
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rows = [ours(args.pose, args.steps, args.seed, checks=False),
            sb3(args.pose, args.steps, args.seed),
            ours(args.pose, args.steps, args.seed, checks=True)]
    ratio = rows[0]["steps_per_s"] / rows[1]["steps_per_s"]
    print(json.dumps({"pose": args.pose, "budget": args.steps, "seed": args.seed, "rows": rows,
                      "gaitlab_over_sb3_steps_per_s": ratio}, indent=2))
    print(f"\n| learner (pose {args.pose}, seed {args.seed}, budget {args.steps}) "
          "| env steps | wall s | steps/s | greedy pose found |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        at = f" (verified at step {r['found_at_step']})" if r.get("found_at_step") else ""
        print(f"| {r['learner']} | {r['env_steps']} | {r['wall_s']:.1f} | {r['steps_per_s']:.0f} "
              f"| {r['found']}{at} |")
    print(f"\ngaitlab's DQN steps {ratio:.2f} times as many environment steps a second as SB3's.")


if __name__ == "__main__":
    sys.exit(main())
