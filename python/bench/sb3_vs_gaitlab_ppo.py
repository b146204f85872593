"""One PPO iteration of Stable-Baselines3 against one of gaitlab's, on the same
environment and batch (``make bench-python``).

An iteration is what both learners repeat: collect ``rollout_steps`` steps from
each of ``num_envs`` environments, then ``update_epochs`` passes of
``minibatches`` minibatches over that batch. Both learn ``NaoJointWalk-v2`` of one
preset file, written here: the shipped ``joint_walk`` preset (its teacher, its
randomised training episodes) with the PPO table below laid over it, so that both
sides read the same numbers:

- gaitlab: ``gaitlab walk continuous --preset FILE --steps K``; an iteration's time
  is the batch over its ``steps_per_s`` in ``DIR/walker/ppo_metrics.jsonl``
  (collection and update; the greedy check between iterations is outside it).
  Its environments step side by side on rayon's threads, the update on one.
- Stable-Baselines3: ``PPO("MlpPolicy")`` over ``gymnasium.make`` of the same
  preset, with ``n_steps``, ``batch_size`` (batch / minibatches), ``n_epochs``,
  γ, λ, clip, the value and entropy weights, the gradient clip, the learning rate,
  Adam's ε, 64-64 tanh networks, a log-std of 0 and ``VecNormalize`` (observations
  and rewards, clipped to 10) set alike; its iteration is timed from one rollout's
  start to the next (``BaseCallback``), split into collection and update. It runs
  twice: with ``DummyVecEnv`` (SB3's default, the environments one after another)
  and with ``SubprocVecEnv`` (a process an environment), PyTorch on as many
  threads as there are cores.

What is not the same: ``target_kl`` is off on both (gaitlab's preset stops its
epochs at an approximate KL of 0.05, SB3 at 1.5 times its target, on different
estimates; an early stop would make the update's work differ); gaitlab anneals
its learning rate, SB3 keeps it (no cost either way). The first iteration of each
is left out of the median (warm-up).

Prints one JSON object and a markdown table.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import gymnasium
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

import gaitlab


def bench_preset(path, a):
    """The preset both learn: ``joint_walk`` with the benchmark's PPO table."""
    path.write_text(
        'extends = "joint_walk"\n'
        "[joint_walk]\n"
        # One greedy check, after the budget: none between the timed iterations.
        f"check_every_steps = {a.iterations * a.num_envs * a.rollout_steps}\n"
        "[joint_walk.ppo]\n"
        f"num_envs = {a.num_envs}\nrollout_steps = {a.rollout_steps}\n"
        f"minibatches = {a.minibatches}\nupdate_epochs = {a.epochs}\n"
        "gamma = 0.99\ngae_lambda = 0.95\nclip_coef = 0.2\nent_coef = 0.0\nvf_coef = 0.5\n"
        "max_grad_norm = 0.5\nlearning_rate = 3e-4\nadam_epsilon = 1e-5\nhidden = [64, 64]\n"
        "init_log_std = 0.0\nnormalize_observations = true\nnormalize_rewards = true\n"
        # Effectively no target: every epoch runs (see the docstring).
        "target_kl = 1e30\n"
    )


def gaitlab_ppo(preset, a, out):
    steps = a.iterations * a.num_envs * a.rollout_steps
    subprocess.run(
        [str(gaitlab.cli_path()), "walk", "continuous", "--preset", str(preset),
         "--steps", str(steps), "--seed", str(a.seed), "--out", str(out), "--json"],
        capture_output=True, text=True, check=True,
    )
    lines = (out / "walker" / "ppo_metrics.jsonl").read_text().splitlines()
    metrics = [json.loads(line) for line in lines]
    batch = a.num_envs * a.rollout_steps
    iterations = [batch / m["steps_per_s"] for m in metrics]
    return {"learner": "gaitlab PPO", "iterations_s": iterations,
            "wall_s": metrics[-1]["wall_s"], "env_steps": metrics[-1]["steps"]}


class IterationTimer(BaseCallback):
    """The start and end of each rollout: collection between them, the update after."""

    def __init__(self):
        super().__init__()
        self.starts, self.ends = [], []

    def _on_rollout_start(self):
        self.starts.append(time.perf_counter())

    def _on_rollout_end(self):
        self.ends.append(time.perf_counter())

    def _on_step(self):
        return True


def sb3_ppo(preset, a, vec):
    torch.set_num_threads(os.cpu_count() or 1)
    venv = make_vec_env("gaitlab/NaoJointWalk-v2", n_envs=a.num_envs, seed=a.seed,
                        # make_vec_env asks for "rgb_array" unless told: there are no pixels here.
                        env_kwargs={"preset": str(preset), "render_mode": None},
                        vec_env_cls=SubprocVecEnv if vec == "subproc" else DummyVecEnv)
    venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0, clip_reward=10.0,
                        gamma=0.99)
    model = PPO(
        "MlpPolicy", venv,
        n_steps=a.rollout_steps, batch_size=a.num_envs * a.rollout_steps // a.minibatches,
        n_epochs=a.epochs, gamma=0.99, gae_lambda=0.95, clip_range=0.2, ent_coef=0.0,
        vf_coef=0.5, max_grad_norm=0.5, learning_rate=3e-4, target_kl=None,
        policy_kwargs={"net_arch": {"pi": [64, 64], "vf": [64, 64]},
                       "activation_fn": torch.nn.Tanh, "log_std_init": 0.0,
                       "optimizer_kwargs": {"eps": 1e-5}},
        seed=a.seed, device="cpu", verbose=0,
    )
    timer = IterationTimer()
    started = time.perf_counter()
    model.learn(total_timesteps=a.iterations * a.num_envs * a.rollout_steps, callback=timer)
    done = time.perf_counter()
    venv.close()
    nexts = timer.starts[1:] + [done]
    return {"learner": f"Stable-Baselines3 PPO ({'SubprocVecEnv' if vec == 'subproc' else 'DummyVecEnv'})",
            "iterations_s": [n - s for s, n in zip(timer.starts, nexts)],
            "collect_s": [e - s for s, e in zip(timer.starts, timer.ends)],
            "update_s": [n - e for e, n in zip(timer.ends, nexts)],
            "wall_s": done - started, "env_steps": int(model.num_timesteps)}


def median_after_first(xs):
    return statistics.median(xs[1:] if len(xs) > 1 else xs)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--num-envs", type=int, default=8)
    parser.add_argument("--rollout-steps", type=int, default=256)
    parser.add_argument("--minibatches", type=int, default=32)
    parser.add_argument("--epochs", type=int, default=10)
    parser.add_argument("--iterations", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    a = parser.parse_args()
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        preset = Path(tmp) / "bench_ppo.toml"
        bench_preset(preset, a)
        gymnasium.make("gaitlab/NaoJointWalk-v2", preset=str(preset)).close()  # checks the preset
        rows = [gaitlab_ppo(preset, a, Path(tmp) / "run"),
                sb3_ppo(preset, a, "dummy"), sb3_ppo(preset, a, "subproc")]
    for r in rows:
        r["iteration_s"] = median_after_first(r["iterations_s"])
        r["steps_per_s"] = a.num_envs * a.rollout_steps / r["iteration_s"]
        for part in ("collect_s", "update_s"):
            if part in r:
                r[part.replace("_s", "_median_s")] = median_after_first(r[part])
    ours = rows[0]["iteration_s"]
    ratios = {r["learner"]: r["iteration_s"] / ours for r in rows[1:]}
    batch = f"{a.num_envs} x {a.rollout_steps}, {a.minibatches} minibatches, {a.epochs} epochs"
    print(json.dumps({"batch": batch, "iterations": a.iterations, "seed": a.seed,
                      "cores": os.cpu_count(), "load_average_1min": load, "rows": rows,
                      "sb3_iteration_over_gaitlab": ratios}, indent=2))
    print(f"\n| learner (NaoJointWalk-v2, {batch}) | one iteration, s (median) "
          "| collection, s | update, s | steps/s | x gaitlab's time |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        c = f"{r['collect_median_s']:.2f}" if "collect_median_s" in r else "-"
        u = f"{r['update_median_s']:.2f}" if "update_median_s" in r else "-"
        print(f"| {r['learner']} | {r['iteration_s']:.2f} | {c} | {u} | {r['steps_per_s']:.0f} "
              f"| {r['iteration_s'] / ours:.2f} |")
    print(f"\nload average (1 min) at the start: {load:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    sys.exit(main())
