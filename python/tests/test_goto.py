"""Level 3 through Gymnasium: `goto` over activities learned by the command line."""

from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gaitlab
from cli import TEST_DATA, gaitlab_cli

SMOKE_GAIT = TEST_DATA / "smoke_gait.toml"
LIBRARY = Path(__file__).parent / "data" / "poses.toml"
ACTIVITIES = ["turn_left", "walk_backward"]


@pytest.fixture(scope="module")
def learned(tmp_path_factory):
    """Two activities learned briefly on the test library, and a preset whose goto
    acts with them in episodes of 3 s."""
    root = tmp_path_factory.mktemp("goto")
    preset = root / "goto.toml"
    preset.write_text(
        f"extends = {str(SMOKE_GAIT)!r}\n"
        "[activity.turn_left]\nmax_episode_s = 1.0\n"
        "[activity.walk_backward]\ngoal_distance_m = 0.3\nmax_episode_s = 1.0\n"
        f"[goto]\nactivities = {ACTIVITIES!r}\nmax_episode_s = 3.0\n".replace("'", '"')
    )
    for name in ACTIVITIES:
        gaitlab_cli("activity", "learn", name, "--steps", "30", "--robust-trials", "1",
                    "--poses", LIBRARY, "--preset", preset, "--out", root / "activities" / name)
    return root / "activities", str(preset)


def make_goto(learned, **kwargs):
    activities, preset = learned
    return gymnasium.make("gaitlab/NaoGoto-v1", activities=str(activities), preset=preset, **kwargs)


def test_goto_passes_gymnasiums_checker_with_the_rust_spaces(learned):
    env = make_goto(learned).unwrapped
    check_env(env, skip_render_check=True)
    assert env.rust_id == "NaoGoto-v1"
    assert env.action_space == gymnasium.spaces.Discrete(len(ACTIVITIES))
    assert env.observation_space.shape == (4,)


def test_a_goto_step_runs_an_activity_toward_a_seeded_marker(learned):
    env = make_goto(learned, training=False)
    first, _ = env.reset(seed=3)
    # The marker is 0.5-2 m away; the heading error is observed as a unit vector.
    assert 0.5 - 0.05 <= np.hypot(first[0], first[1]) <= 2.0 + 0.05
    assert abs(np.hypot(first[2], first[3]) - 1.0) < 1e-5
    obs, reward, terminated, truncated, info = env.step(0)
    assert info["activity"] == "turn_left"
    assert set(info["reward_terms"]) >= {"time", "progress"}
    for key in ["distance_m", "heading_error_deg", "truth_distance_m", "truth_heading_error_deg"]:
        assert np.isfinite(info[key]), key
    assert info["sim_time_s"] == pytest.approx(1.2, abs=0.01) and not info["reached"]
    # The same seed gives the same marker and the same step.
    again, _ = env.reset(seed=3)
    assert np.array_equal(again, first)
    assert np.array_equal(env.step(0)[0], obs)
    other, _ = env.reset(seed=4)
    assert not np.array_equal(other, first)
    assert env.step(1)[4]["activity"] == "walk_backward"


def test_a_goto_replay_draws_the_marker_and_a_vector_of_them_steps(learned, tmp_path):
    env = make_goto(learned, training=False, render_mode="html", html_path=str(tmp_path / "g.html"))
    env.reset(seed=0)
    env.step(0)
    html = env.render()
    assert "gymnasium NaoGoto-v1" in html and '"marker":{' in html
    # One step runs its activity 1.2 s; the replay shows it frame by frame.
    assert env.unwrapped._env.replay_frames > 20
    activities, preset = learned
    envs = gaitlab.make_vec("goto", num_envs=2, activities=activities, preset=preset)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 4)
    obs, rewards, *_ = envs.step(np.array([0, 1]))
    assert obs.shape == (2, 4) and rewards.shape == (2,)


def test_goto_refuses_activities_it_cannot_find(learned, tmp_path):
    _, preset = learned
    with pytest.raises(ValueError, match="has no learned turn_left"):
        gymnasium.make("gaitlab/NaoGoto-v1", activities=str(tmp_path), preset=preset)
