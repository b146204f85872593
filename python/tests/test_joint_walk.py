"""The walk by continuous control, ``gaitlab/NaoJointWalk-v2``, through Gymnasium:
``Box`` spaces, the Rust environment's own time limit, and box actions refused, not
clipped. The episodes are the tiny preset's (2 s, 100 steps) that the Rust tests
share."""

from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gaitlab

# The smallest `walk continuous` that learns at all, shared with the Rust tests.
TINY = Path(__file__).resolve().parents[2] / "crates" / "gaitlab" / "tests" / "data" / "tiny_joint_walk.toml"


def make(**kwargs):
    return gymnasium.make("gaitlab/NaoJointWalk-v2", preset=str(TINY), **kwargs)


def steps(env, actions, seed):
    """The observations, rewards and flags of ``actions`` from a reset with ``seed``."""
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        out.append((obs, reward, terminated, truncated))
        if terminated or truncated:
            break
    return out


def same(a, b):
    for x, y in zip(a, b, strict=True):
        if isinstance(x, tuple):
            assert np.array_equal(x[0], y[0]) and x[1:] == y[1:]
        else:
            assert np.array_equal(x, y)


@pytest.mark.parametrize("training", [True, False], ids=["training", "nominal"])
def test_the_joint_walk_passes_gymnasiums_checker(training):
    env = make(training=training)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_the_spaces_are_float32_boxes_of_the_rust_environment():
    env = make().unwrapped
    assert env.rust_id == "NaoJointWalk-v2"
    assert env.action_space == gymnasium.spaces.Box(-1.0, 1.0, (11,), np.float32)
    assert env.observation_space.shape == (53,)
    assert env.observation_space.dtype == np.float32
    # The shipped preset's walk (its teacher fitted) has the same spaces.
    shipped = gaitlab.NaoJointWalkEnv()
    assert shipped.action_space == env.action_space
    assert shipped.observation_space == env.observation_space
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and env.observation_space.contains(obs) and info == {}


def test_a_seed_gives_the_same_episode_and_another_seed_another():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (30, 11)).astype(np.float32)
    env = make()
    first = steps(env, actions, seed=3)
    same(first, steps(env, actions, seed=3))
    # A second environment of the same seed walks the same episode.
    same(first, steps(make(), actions, seed=3))
    # The shipped preset draws physics, posture and noise per episode: one seed,
    # one episode; another seed, another start.
    shipped = gaitlab.NaoJointWalkEnv()
    drawn = steps(shipped, actions, seed=3)
    same(drawn, steps(shipped, actions, seed=3))
    assert not np.array_equal(drawn[0], steps(shipped, actions, seed=4)[0])


def test_a_step_s_reward_is_its_terms_and_info_reads_the_ground_truth():
    env = make()
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(np.zeros(11, np.float32))
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    assert {"alive", "fall", "velocity", "heading", "imitation"} <= set(info["reward_terms"])
    assert reward == pytest.approx(sum(info["reward_terms"].values()), abs=1e-5)
    assert info["torso_height_m"] > 0.25 and abs(info["forward_m"]) < 0.01
    assert 0.0 <= info["phase"] < 1.0 and info["elapsed_steps"] == 1
    assert info["episode_s"] == pytest.approx(0.02) and info["fell"] is False
    assert len(info["load_share"]) == 2


def test_the_rust_time_limit_ends_the_episode_and_no_wrapper_changes_it():
    env = make()
    assert env.spec.max_episode_steps is None  # the Rust environment truncates
    assert env.unwrapped.max_episode_steps == 100  # 2 s at 20 ms
    env.reset(seed=0)
    for n in range(1, 101):
        _, _, terminated, truncated, info = env.step(np.zeros(11, np.float32))
        if terminated or truncated:
            break
    assert info["elapsed_steps"] == n
    # Terminated by a fall before the limit, or truncated exactly at it.
    assert terminated or (truncated and n == 100)


def test_bad_actions_are_refused_by_name_and_change_nothing():
    env = make().unwrapped
    zero = np.zeros(11, np.float32)
    env.reset(seed=5)
    nan = zero.copy()
    nan[4] = np.nan
    big = zero.copy()
    big[2] = 1.5
    with pytest.raises(ValueError, match=r"action component 4 is NaN, not a finite number"):
        env.step(nan)
    with pytest.raises(ValueError, match=r"action component 2 = 1.5 is outside the box \[-1, 1\]"):
        env.step(big)
    with pytest.raises(ValueError, match=r"action component 0 is -inf"):
        env.step(np.full(11, -np.inf))
    with pytest.raises(ValueError, match=r"action of shape \(10,\): the action space is a box of shape \(11,\)"):
        env.step(np.zeros(10))
    with pytest.raises(ValueError, match=r"action of shape \(1, 11\)"):
        env.step(zero[None, :])
    with pytest.raises(ValueError, match="give real numbers"):
        env.step([True] * 11)
    # The Rust environment refuses a wrong length itself, in its own words.
    with pytest.raises(ValueError, match="action has 12 components: the action space is a box of 11"):
        env._env.step(np.zeros(12, np.float32))
    # None of them was taken: the episode goes on as if they were never sent.
    after = env.step(zero)
    fresh = make().unwrapped
    fresh.reset(seed=5)
    want = fresh.step(zero)
    assert np.array_equal(after[0], want[0]) and after[1:4] == want[1:4]
    assert after[4]["elapsed_steps"] == 1


def test_a_preset_without_the_table_or_with_a_bad_field_is_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match=r"preset tuned has no \[joint_walk\] table"):
        gaitlab.NaoJointWalkEnv(preset="tuned")
    bad = tmp_path / "bad.toml"
    bad.write_text("[joint_walk.task]\nepisode_s = -1.0\n")
    with pytest.raises(ValueError, match=r"bad.toml.*joint_walk.episode_s = -1"):
        gaitlab.NaoJointWalkEnv(preset=str(bad))
    bad.write_text('[joint_walk]\ntrain_terrains = ["moon"]\n')
    with pytest.raises(ValueError, match=r"joint_walk.train_terrains.*moon"):
        gaitlab.NaoJointWalkEnv(preset=str(bad))


def test_the_html_render_mode_records_the_walk(tmp_path):
    page = tmp_path / "walk.html"
    env = make(render_mode="html", html_path=str(page))
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros(11, np.float32))
    assert env.unwrapped._env.html() == env.render() == page.read_text()
    assert "NaoJointWalk-v2" in page.read_text()


def test_stable_baselines3_ppo_learns_on_it():
    """SB3's PPO as a client (where SB3 is installed: ``make bench-python``'s
    .venv-bench; the test environment keeps PyTorch out)."""
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = make()
    sb3_check_env(env.unwrapped)
    model = sb3.PPO("MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=128)
    assert model.num_timesteps == 128
    action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
    assert env.action_space.contains(action)


def test_a_command_walker_preset_is_its_own_environment(tmp_path):
    preset = tmp_path / "commands.toml"
    preset.write_text(TINY.read_text() + "\n[joint_walk.task.commands]\nhold_s = [0.5, 1.0]\n")
    env = gymnasium.make("gaitlab/NaoCommandWalk-v1", preset=str(preset))
    assert env.unwrapped.rust_id == "NaoCommandWalk-v1"
    assert env.observation_space.shape == (55,)
    check_env(env.unwrapped, skip_render_check=True)
    env.reset(seed=3)
    _, _, _, _, info = env.step(np.zeros(11, dtype=np.float32))
    assert len(info["command"]) == 3 and "turn" in info["reward_terms"]
    # Each registration takes its own presets only.
    with pytest.raises(ValueError, match="makes NaoCommandWalk-v1.*gaitlab/NaoCommandWalk-v1"):
        gymnasium.make("gaitlab/NaoJointWalk-v2", preset=str(preset))
    with pytest.raises(ValueError, match="makes NaoJointWalk-v2"):
        gymnasium.make("gaitlab/NaoCommandWalk-v1", preset=str(TINY))
