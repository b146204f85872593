"""gaitlab's environments through Gymnasium, as a Python user reaches them."""

from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gaitlab

LIBRARY = Path(__file__).parent / "data" / "poses.toml"


def make_pose(**kwargs):
    return gymnasium.make("gaitlab/NaoPose-v1", **kwargs)


def make_walk(**kwargs):
    return gymnasium.make("gaitlab/NaoWalk-v1", poses=str(LIBRARY), **kwargs)


def short_preset(tmp_path, table, steps):
    """A preset file: a shipped one with a short episode limit."""
    path = tmp_path / "short.toml"
    path.write_text(f'extends = "tuned"\n[{table}]\nmax_episode_steps = {steps}\n')
    return str(path)


@pytest.mark.parametrize(
    "make",
    [
        lambda: make_pose(pose=1),
        lambda: make_pose(pose=13, preset="gait"),
        lambda: make_walk(action_time=0.15),
        lambda: make_walk(preset="gait", action_time=0.2),
        lambda: make_walk(preset="gait", activity="turn_left"),
    ],
    ids=["pose-1-paper", "pose-13-gait", "walk-tuned", "walk-course-gait", "turn-left-gait"],
)
def test_every_environment_passes_gymnasiums_checker(make):
    env = make()
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_spaces_are_the_rust_environments_own():
    pose = make_pose(pose=3).unwrapped
    assert pose.rust_id == "NaoPose3-v1"
    assert pose.action_space == gymnasium.spaces.Discrete(20)
    assert pose.observation_space.shape == (4,)
    # Eq. 1-2 cannot leave the sole's sensor rectangle: finite, symmetric bounds.
    assert np.all(np.isfinite(pose.observation_space.low))
    assert np.allclose(pose.observation_space.low, -pose.observation_space.high)
    # A stepping pose adds both feet's loads and the swing foot's place ...
    assert make_pose(pose=13).unwrapped.observation_space.shape == (8,)
    # ... and the gait preset the joint targets of the lead joints.
    assert make_pose(pose=13, preset="gait").unwrapped.observation_space.shape[0] > 8
    walk = make_walk().unwrapped
    assert walk.rust_id == "NaoWalk-v1"
    assert walk.action_space == gymnasium.spaces.Discrete(4)
    course = make_walk(preset="gait").unwrapped
    assert course.rust_id == "NaoWalkCourse-v1"
    assert course.observation_space.shape == (17,)


def test_a_step_reports_terminated_and_truncated_apart_with_its_reward_terms(tmp_path):
    env = make_pose(pose=3, preset=short_preset(tmp_path, "pose", 3))
    obs, info = env.reset(seed=0)
    n = env.action_space.n  # tuned's 20 base modules and 2 extra joints
    assert info["action_mask"].dtype == bool and info["action_mask"].shape == (n,)
    ends = []
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(0)
        assert obs.dtype == np.float32 and env.observation_space.contains(obs)
        assert set(info["reward_terms"]) == {"goal", "fall", "progress"}
        assert reward == pytest.approx(sum(info["reward_terms"].values()), abs=1e-6)
        assert isinstance(info["zmp_left_cm"], list) and not info["truth_fell"]
        ends.append((terminated, truncated))
    # Standing still for three steps: the time limit, not the task, ends it.
    assert ends == [(False, False), (False, False), (False, True)]


def run(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    trace = [obs]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        trace.append(np.append(obs, reward))
        if terminated or truncated:
            break
    return np.concatenate(trace)


def test_a_seed_gives_the_same_episode_and_another_seed_another():
    # The gait preset trains walks from a randomised posture with sensor noise.
    actions = [0, 1, 2, 3, 2, 1] * 3
    a = run(make_walk(preset="gait"), 7, actions)
    b = run(make_walk(preset="gait"), 7, actions)
    c = run(make_walk(preset="gait"), 8, actions)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    # Its nominal task has neither.
    d = run(make_walk(preset="gait", training=False), 8, actions)
    e = run(make_walk(preset="gait", training=False), 9, actions)
    assert np.array_equal(d, e)


def test_a_vector_of_environments_is_each_environment_with_its_seed(tmp_path):
    preset = short_preset(tmp_path, "walk", 4)
    envs = gaitlab.make_vec("walk", num_envs=3, poses=LIBRARY, preset=preset, action_time=0.15)
    assert envs.num_envs == 3 and envs.rust_id == "NaoWalk-v1"
    obs, info = envs.reset(seed=10)
    assert obs.shape == (3, 11) and info["action_mask"].shape == (3, 4)
    actions = np.array([0, 1, 2])
    rows = [obs]
    for _ in range(4):
        obs, rewards, terminated, truncated, _ = envs.step(actions)
        rows.append(obs)
    assert truncated.all() and not terminated.any()
    # Each row is the single environment seeded seed + i.
    for i in range(3):
        single = make_walk(preset=preset, action_time=0.15)
        o, _ = single.reset(seed=10 + i)
        assert np.array_equal(o, rows[0][i])
        for t in range(4):
            o, *_ = single.step(int(actions[i]))
            assert np.array_equal(o, rows[t + 1][i])
    # Next-step autoreset: the step after the end starts new episodes.
    obs, rewards, terminated, truncated, _ = envs.step(actions)
    assert not terminated.any() and not truncated.any() and (rewards == 0).all()


def test_a_short_q_learning_loop_runs_on_the_gymnasium_api():
    """A linear Q-learner with epsilon-greedy over the allowed actions, 150 steps
    on the walk (whose progress term pays from the first step): the API a Python
    learner uses, end to end."""
    env = make_walk(action_time=0.15)
    rng = np.random.default_rng(0)
    n_obs, n_act = env.observation_space.shape[0], env.action_space.n
    w = np.zeros((n_act, n_obs + 1))
    obs, info = env.reset(seed=0)
    returns, total = [], 0.0
    for step in range(150):
        x = np.append(obs, 1.0)
        allowed = np.flatnonzero(info["action_mask"])
        q = w @ x
        a = rng.choice(allowed) if rng.random() < 0.3 else allowed[np.argmax(q[allowed])]
        obs, reward, terminated, truncated, info = env.step(a)
        target = reward + (0.0 if terminated else 0.9 * np.max(w @ np.append(obs, 1.0)))
        w[a] += 0.05 * (target - q[a]) * x
        total += reward
        if terminated or truncated:
            returns.append(total)
            total = 0.0
            obs, info = env.reset()
    assert np.all(np.isfinite(w)) and np.any(w != 0)
    assert all(np.isfinite(returns))


def test_bad_arguments_are_refused_with_what_was_wrong(tmp_path):
    with pytest.raises(ValueError, match="pose 99"):
        make_pose(pose=99)
    with pytest.raises(ValueError, match="nowhere.toml"):
        make_pose(pose=1, preset=str(tmp_path / "nowhere.toml"))
    with pytest.raises(ValueError, match="action_time 5"):
        make_walk(action_time=5.0)
    env = make_pose(pose=1)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action 20: the actions are 0 to 19"):
        env.step(20)
    with pytest.raises(ValueError, match="render_mode 'human'"):
        gaitlab.NaoPoseEnv(pose=1, render_mode="human")


def test_pose_999_a_missing_library_and_action_1_7_are_refused_by_name(tmp_path):
    # A pose past a byte is a pose that does not exist, not an integer overflow.
    for pose in (999, -1):
        with pytest.raises(ValueError, match=rf"pose {pose}: there are poses 1-12"):
            make_pose(pose=pose)
    with pytest.raises(ValueError, match="pose 999: there are poses 1-12"):
        gaitlab.make_vec("pose", 2, pose=999)
    # A library that is not there is said to be missing.
    missing = tmp_path / "nope.toml"
    with pytest.raises(FileNotFoundError, match=r"poses .*nope.toml.*: no such file"):
        gymnasium.make("gaitlab/NaoWalk-v1", poses=str(missing))
    # An action is an integer: 1.7 (or 1.0, True) is not taken as action 1.
    env = make_pose(pose=1).unwrapped
    env.reset(seed=0)
    for action in (1.7, 1.0, True, "1", np.array([1])):
        with pytest.raises(ValueError, match="give an integer, the actions are 0 to 19"):
            env.step(action)
    assert env.step(np.int64(1))[4]["action_mask"].shape == (20,)
    envs = gaitlab.make_vec("pose", 2, pose=1)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="give integers, the actions are 0 to 19"):
        envs.step(np.array([1.7, 0.0]))
    envs.step(np.array([1, 0]))


def test_the_html_render_mode_writes_the_episode_as_a_replay_page(tmp_path):
    page = tmp_path / "walk.html"
    env = make_walk(action_time=0.15, render_mode="html", html_path=str(page))
    env.reset(seed=0)
    for a in [0, 1, 2, 3] * 5:
        env.step(a)
    html = env.render()
    assert html.startswith("<!DOCTYPE html>") and "gymnasium NaoWalk-v1" in html
    assert page.read_text() == html
    # A frame at the reset and one after each step of 0.15 s (the page keeps
    # frames at least 20 ms apart).
    assert env.unwrapped._env.replay_frames == 21
    env.reset(seed=1)
    assert env.unwrapped._env.replay_frames == 1
    assert gaitlab.NaoPoseEnv(pose=1).render() is None


def test_a_walk_runs_on_a_named_terrain_and_a_bad_one_is_refused():
    env = make_walk(action_time=0.15, terrain="bumps-1cm", training=False, render_mode="html")
    env.reset(seed=0)
    for a in [0, 1, 2, 3] * 3:
        env.step(a)
    html = env.render()
    # The replay names its terrain and carries the ground's heights.
    assert '"terrain":"bumps-1cm"' in html and '"ground":{' in html
    flat = make_walk(action_time=0.15, training=False, render_mode="html")
    flat.reset(seed=0)
    assert '"terrain":"flat"' in flat.render() and '"ground":' not in flat.render()
    with pytest.raises(ValueError, match="--terrain moon"):
        make_walk(terrain="moon")
    envs = gaitlab.make_vec("walk", num_envs=2, poses=LIBRARY, terrain="ramp-up-4")
    envs.reset(seed=0)
    envs.step(np.array([0, 1]))


def test_a_walk_takes_an_activity_of_the_preset_and_refuses_an_unknown_one():
    env = make_walk(preset="gait", activity="turn_left", training=False)
    env.reset(seed=0)
    _, _, terminated, _, info = env.step(0)
    # One pose held 0.15 s turns the standing robot by little, and a turn's yaw is
    # its progress, not a cost.
    assert abs(info["turned_deg"]) < 10 and 0 <= info["drift_m"] < 0.05
    assert "heading" not in info["reward_terms"] and "progress" in info["reward_terms"]
    assert not terminated
    # The same library walking forward costs its heading.
    forward = make_walk(preset="gait", training=False)
    forward.reset(seed=0)
    assert "heading" in forward.step(0)[4]["reward_terms"]
    with pytest.raises(ValueError, match="moonwalk.*turn_left"):
        make_walk(preset="gait", activity="moonwalk")
    with pytest.raises(ValueError, match=r"\[activity.turn_left\]"):
        make_walk(preset="tuned", activity="turn_left")


def test_sitting_and_the_hello_gesture_read_the_torso_and_the_hand():
    # The test library's standing poses do not sit: the torso stays at StandInit's
    # height above the feet, both feet loaded, and no stroke is made.
    env = make_walk(preset="activities", activity="sit_down", training=False)
    env.reset(seed=0)
    _, _, terminated, _, info = env.step(0)
    assert 0.25 < info["torso_height_m"] < 0.28 and not terminated
    assert all(0.3 < share < 0.7 for share in info["load_share"])
    assert info["strokes"] == 0
    hello = make_walk(preset="activities", activity="hello", training=False)
    observation, _ = hello.reset(seed=0)
    # The course's 17 values, the right hand's height and reach, the strokes made.
    assert observation.shape == (20,) and observation[17] < 0 and observation[19] == 0
    assert hello.step(0)[4]["strokes"] == 0
    # Standing up starts from the crouch, which this library does not hold.
    with pytest.raises(ValueError, match=r"walk.start_pose = 24"):
        make_walk(preset="activities", activity="stand_up")
