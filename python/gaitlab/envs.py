"""The Gymnasium classes over the Rust environments of ``gaitlab._native``.

Everything is computed in Rust; these classes hold the spaces and pass the
arrays through.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from gaitlab import _native


def _discrete(action: Any, n: int) -> int:
    """``action`` as the index of one of ``n`` discrete actions: an integer, a NumPy
    integer or a 0-d integer array, as ``spaces.Discrete`` holds them. Anything
    else (``1.7``, ``1.0``, ``True``, ``"1"``) is refused rather than truncated."""
    a = np.asarray(action)
    if a.shape != () or not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"action {action!r}: give an integer, the actions are 0 to {n - 1}")
    return int(a)


def _box(action: Any, space: spaces.Box) -> np.ndarray:
    """``action`` as the float32 vector the Rust environment steps: an array (or a
    sequence) of real numbers of the box's shape. Its values are not touched: one
    that is NaN or outside the box is refused by the Rust environment, not clipped."""
    a = np.asarray(action)
    if a.dtype.kind not in "iuf":
        raise ValueError(
            f"action {action!r}: give real numbers, {space.shape[0]} values in the box"
        )
    if a.shape != space.shape:
        raise ValueError(
            f"action of shape {a.shape}: the action space is a box of shape {space.shape}"
        )
    return np.ascontiguousarray(a, dtype=np.float32)


class _Recorded(gymnasium.Env):
    """What every environment here shares: a reset that re-seeds the Rust
    environment, and the replay of its episodes.

    ``render_mode="html"`` records each episode (a frame per step) and
    ``render()`` returns it as gaitlab's 3D replay page, one self-contained
    HTML file, also written to ``html_path`` when that is given.
    """

    metadata = {"render_modes": ["html"], "render_fps": 50}  # the page plays in real time

    def __init__(self, native: Any, render_mode: str | None = None, html_path: str | None = None):
        if render_mode not in (None, "html"):
            raise ValueError(
                f"render_mode {render_mode!r}: gaitlab's environments render 'html' "
                "(a 3D replay page) or nothing"
            )
        self._env = native
        self.render_mode = render_mode
        self.html_path = html_path
        if render_mode == "html":
            native.record_replay()

    def render(self):
        if self.render_mode != "html":
            return None
        page = self._env.html()
        if self.html_path is not None:
            path = Path(self.html_path)
            part = path.with_name(f".{path.name}.part")
            part.write_text(page)
            part.replace(path)
        return page

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None and not 0 <= seed < 2**64:
            raise ValueError(f"seed {seed}: from 0 to 2**64 - 1")
        return self._env.reset(seed)


class _NaoEnv(_Recorded):
    """What the pose, walk and goto environments share: discrete actions, some
    masked in some states."""

    def __init__(self, native: Any, render_mode: str | None = None, html_path: str | None = None):
        super().__init__(native, render_mode, html_path)
        self.rust_id, low, high, n_actions = native.spec
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Discrete(n_actions)

    def step(self, action):
        return self._env.step(_discrete(action, self.action_space.n))

    def action_masks(self) -> np.ndarray:
        """The actions allowed now (also in ``info["action_mask"]``)."""
        return self._env.action_mask()


class NaoPoseEnv(_NaoEnv):
    """Level 1: reach pose ``pose`` (1-12 the paper's, 13-20 stepping) by the
    20 base modules, observing both feet's ZMP (and, for a stepping pose, the
    feet's loads and the swing foot's place).

    ``preset`` names a shipped preset (``paper``, ``tuned``, ``gait``) or a
    file; ``robot`` a robot of the data folder or a robot TOML;
    ``fall_module`` a fall module built by ``gaitlab fall build`` (ground
    truth when not given).
    """

    def __init__(
        self,
        pose: int = 1,
        preset: str = "paper",
        robot: str = "nao",
        fall_module: str | None = None,
        render_mode: str | None = None,
        html_path: str | None = None,
    ):
        super().__init__(_native.Env.pose(pose, preset, robot, fall_module), render_mode, html_path)


class NaoWalkEnv(_NaoEnv):
    """Level 2: walk by choosing poses of the library ``poses`` (a
    ``poses.toml`` written by ``gaitlab poses learn``) every ``action_time``
    seconds (the preset's when not given). With ``training`` (the default) the
    episodes are randomised as gaitlab's own level 2 trains (the preset's
    ``walk_learning.train_noise``, ``train_start_perturbation_deg``,
    ``train_stiffness_spread_pct`` and ``train_terrains``);
    ``training=False`` gives the nominal task of its greedy checks. ``terrain``
    names a shipped terrain (``"ramp-up-4"``, ``"bumps-1cm"``, ``"friction-0.3"``,
    ...) or a terrain file, in place of the preset's flat floor. ``activity``
    (``"walk_backward"``, ``"side_left"``, ``"turn_left"``, ``"sit_down"``,
    ``"hello"``, ...) is another activity of the preset's ``[activity.NAME]`` in
    place of its walk (``preset="gait"`` has the walks and the turns,
    ``preset="activities"`` sitting down, standing up and the hello gesture too);
    ``info`` then reads ``turned_deg``, ``drift_m``, ``torso_height_m`` and
    ``strokes``."""

    def __init__(
        self,
        poses: str,
        action_time: float | None = None,
        training: bool = True,
        preset: str = "tuned",
        robot: str = "nao",
        fall_module: str | None = None,
        render_mode: str | None = None,
        html_path: str | None = None,
        terrain: str | None = None,
        activity: str | None = None,
    ):
        native = _native.Env.walk(
            str(poses), action_time, training, preset, robot, fall_module, terrain, activity
        )
        super().__init__(native, render_mode, html_path)


class NaoGotoEnv(_NaoEnv):
    """Level 3: reach a marker placed at random (the preset's ``[goto]``: 0.5-2 m
    away at any bearing, with a heading to face) by choosing, every
    ``goto.option_s`` seconds, one of the activities learned in the folders of
    ``activities`` (``DIR/turn_left/``, ... as ``gaitlab activity learn NAME --out
    DIR/NAME`` writes them; ``goto.activities`` names which, in action order).
    The observation is the marker ahead and to the left by the robot's own
    odometry, and the sine and cosine of the heading error; ``info`` holds the
    activity run, the distance and heading error by the robot's account and by
    ground truth, ``fell`` and ``reached``. With ``training`` (the default) each
    episode starts perturbed as the task's learning does; ``render_mode="html"``
    records the episode with its marker."""

    def __init__(
        self,
        activities: str,
        training: bool = True,
        preset: str = "gait",
        robot: str = "nao",
        fall_module: str | None = None,
        render_mode: str | None = None,
        html_path: str | None = None,
    ):
        native = _native.Env.goto(str(activities), training, preset, robot, fall_module)
        super().__init__(native, render_mode, html_path)


class NaoJointWalkEnv(_Recorded):
    """The walk by continuous control (Rust id ``NaoJointWalk-v2``): every 20 ms
    the action, one value in [-1, 1] per motorised leg joint (11 on the NAO),
    offsets that joint's target from the walk's default posture; the observation
    (53 values on the NAO) is what the robot senses, its last action, a phase
    clock, the command and its heading. It is the environment ``gaitlab walk
    continuous`` learns, built from the ``[joint_walk]`` table of ``preset`` (a
    shipped preset's name, ``joint_walk`` by default, or a file): its teacher's
    cycle fitted, its training terrains read, its settings checked.

    With ``training`` (the default) the episodes are randomised as that learning
    draws them (physics, pushes, terrains, latency); ``training=False`` gives the
    nominal task of its greedy checks. The Rust environment ends an episode by a
    fall (``terminated``) or after ``[joint_walk.task] episode_s``
    (``truncated``; ``max_episode_steps`` steps). An action is refused with a
    ``ValueError`` when it has the wrong shape or holds a NaN or a value outside
    [-1, 1], never clipped. ``info`` holds the reward terms and what the step
    measured by ground truth (``forward_m``, ``torso_height_m``, ``phase``, ...).
    """

    def __init__(
        self,
        preset: str = "joint_walk",
        robot: str = "nao",
        training: bool = True,
        render_mode: str | None = None,
        html_path: str | None = None,
    ):
        super().__init__(_native.JointWalkEnv(str(preset), robot, training), render_mode, html_path)
        self.rust_id, obs_low, obs_high, act_low, act_high = self._env.spec
        if self.rust_id != self.RUST_ID:
            raise ValueError(
                f"preset {str(preset)!r} makes {self.rust_id}, not {self.RUST_ID}: "
                f"make gaitlab/{self.rust_id} for it"
            )
        self.observation_space = spaces.Box(obs_low, obs_high, dtype=np.float32)
        self.action_space = spaces.Box(act_low, act_high, dtype=np.float32)
        self.max_episode_steps: int = self._env.max_episode_steps

    RUST_ID = "NaoJointWalk-v2"

    def step(self, action):
        return self._env.step(_box(action, self.action_space))


class NaoCommandWalkEnv(NaoJointWalkEnv):
    """The command walker (Rust id ``NaoCommandWalk-v1``): the walk by continuous
    control of a preset whose ``[joint_walk.task.commands]`` draws velocity
    commands (forward, leftward, turning); the observation holds the command's
    three parts (55 values on the NAO), ``info["command"]`` the command in force.
    No shipped preset has the table: ``preset`` is a file that adds it."""

    RUST_ID = "NaoCommandWalk-v1"


class NaoVecEnv(VectorEnv):
    """``num_envs`` environments stepped in parallel in Rust (next-step
    autoreset: the step after an episode ends resets that environment and
    ignores its action)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, native: Any):
        self._env = native
        self.num_envs = native.num_envs
        self.rust_id, low, high, n_actions = native.spec
        self.single_observation_space = spaces.Box(low, high, dtype=np.float32)
        self.single_action_space = spaces.Discrete(n_actions)
        self.observation_space = gymnasium.vector.utils.batch_space(
            self.single_observation_space, self.num_envs
        )
        self.action_space = gymnasium.vector.utils.batch_space(
            self.single_action_space, self.num_envs
        )

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(seed)
        return self._env.reset(seed)

    def step(self, actions):
        a = np.asarray(actions)
        if not np.issubdtype(a.dtype, np.integer):
            raise ValueError(
                f"actions {actions!r}: give integers, the actions are 0 to "
                f"{self.single_action_space.n - 1}"
            )
        return self._env.step(a.astype(np.int64))


def make_vec(kind: str, num_envs: int, **kwargs) -> NaoVecEnv:
    """``num_envs`` environments of ``kind`` ``"pose"``, ``"walk"`` or ``"goto"``,
    with the arguments of :class:`NaoPoseEnv`, :class:`NaoWalkEnv` or
    :class:`NaoGotoEnv`."""
    if kind == "pose":
        return NaoVecEnv(_native.VecEnv.pose(num_envs, **kwargs))
    if kind == "walk":
        kwargs["poses"] = str(kwargs["poses"])
        return NaoVecEnv(_native.VecEnv.walk(num_envs, **kwargs))
    if kind == "goto":
        kwargs["activities"] = str(kwargs["activities"])
        return NaoVecEnv(_native.VecEnv.goto(num_envs, **kwargs))
    raise ValueError(f"kind {kind!r}: 'pose', 'walk' or 'goto'")
