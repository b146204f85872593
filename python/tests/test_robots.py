"""Every robot of gaitlab's data folder opens unchanged in MuJoCo's own Python package,
the version gaitlab links, and agrees with what gaitlab reads of it."""

import json
import math
import subprocess
import tomllib
from pathlib import Path

import mujoco
import numpy as np
import pytest

import gaitlab

ROBOTS = sorted(p for p in (gaitlab.data_dir() / "robots").iterdir() if p.is_dir())


def robot_file(folder):
    return folder / f"{folder.name}.toml"


def test_mujoco_is_the_version_gaitlab_links():
    assert mujoco.__version__ == "3.17.0"
    assert len(ROBOTS) >= 2, ROBOTS


@pytest.mark.parametrize("folder", ROBOTS, ids=[p.name for p in ROBOTS])
def test_the_robot_opens_in_mujoco_and_matches_gaitlab(folder):
    spec = tomllib.loads(robot_file(folder).read_text())
    model = mujoco.MjModel.from_xml_path(str(folder / spec["robot"]["mjcf"]))
    data = mujoco.MjData(model)
    # Every joint gaitlab names, with a range; every one with a motor has an actuator.
    followers = {c["joint"] for c in spec.get("coupling", [])}
    for name in spec["joints"]["order"]:
        j = model.joint(name)
        assert model.jnt_limited[j.id], name
        if name not in followers:
            assert model.actuator(name).trnid[0] == j.id, name
    # StandInit lies inside the ranges.
    normalised = set(spec["joints"].get("normalised", []))
    for name, value in spec["stand_init_deg"].items():
        rad = value if name in normalised else math.radians(value)
        lo, hi = model.jnt_range[model.joint(name).id]
        assert lo - 1e-6 <= rad <= hi + 1e-6, (name, value)
    # The mass gaitlab's simulator reports is the one MuJoCo's Python package computes.
    torso = model.body(spec["robot"]["torso_body"]).id
    mujoco.mj_forward(model, data)
    out = subprocess.run(
        [str(gaitlab.cli_path()), "--robot", str(robot_file(folder)), "stand", "--seconds", "1", "--json"],
        capture_output=True, text=True, check=True,
    )
    stand = json.loads(out.stdout)
    assert np.isclose(model.body_subtreemass[torso], stand["mass_kg"], rtol=1e-9)
    # A second of physics in the Python package: nothing diverges.
    for _ in range(500):
        mujoco.mj_step(model, data)
    assert np.all(np.isfinite(data.qpos))


@pytest.mark.parametrize("folder", ROBOTS, ids=[p.name for p in ROBOTS])
def test_every_robot_is_a_gymnasium_pose_environment(folder):
    import gymnasium

    env = gymnasium.make("gaitlab/NaoPose-v1", pose=1, robot=folder.name)
    obs, info = env.reset(seed=0)
    assert obs.shape == (4,)
    # Standing, both feet carry load: neither foot's ZMP reads the no-load (0, 0).
    assert np.any(obs[:2] != 0) and np.any(obs[2:] != 0), obs
    for _ in range(3):
        action = np.flatnonzero(info["action_mask"])[0]  # the first module allowed
        obs, reward, terminated, truncated, info = env.step(action)
        assert np.all(np.isfinite(obs))
        if terminated or truncated:  # the OP3 stands inside pose 1's region
            break
    env.close()
