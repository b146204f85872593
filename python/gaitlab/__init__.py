"""gaitlab's environments for Python: a simulated NAO H25 in MuJoCo that learns
poses (level 1), walks and other activities (level 2) and a task made of
activities (level 3, ``goto``), and walks by continuous control of its leg joints
(``NaoJointWalk-v2``, a ``Box`` action space), stepped in Rust.

The Gymnasium environments are registered on import::

    import gymnasium
    import gaitlab

    env = gymnasium.make("gaitlab/NaoPose-v1", pose=3)
    env = gymnasium.make("gaitlab/NaoWalk-v1", poses="runs/x/poses/poses.toml", action_time=0.15)
    envs = gaitlab.make_vec("pose", num_envs=8, pose=3)
    env = gymnasium.make("gaitlab/NaoJointWalk-v2")  # the preset joint_walk's [joint_walk]

See docs/python.md in the source tree.
"""

import ctypes
import os
from pathlib import Path

_here = Path(__file__).resolve().parent

# The wheel carries MuJoCo beside this file; load it before the extension so
# that the extension's own reference to it is already satisfied.
_mujoco = _here / "lib" / "libmujoco.so.3.17.0"
if _mujoco.exists():
    ctypes.CDLL(str(_mujoco), mode=ctypes.RTLD_GLOBAL)
# ... and the robots, presets and terrains, unless GAITLAB_DATA names others.
if (_here / "data").is_dir() and not os.environ.get("GAITLAB_DATA"):
    os.environ["GAITLAB_DATA"] = str(_here / "data")

from gaitlab import _native  # noqa: E402
from gaitlab.envs import (  # noqa: E402
    NaoGotoEnv,
    NaoJointWalkEnv,
    NaoCommandWalkEnv,
    NaoPoseEnv,
    NaoVecEnv,
    NaoWalkEnv,
    make_vec,
)
from gaitlab._native import Network  # noqa: E402

import gymnasium  # noqa: E402

__version__ = _native.__version__
__all__ = [
    "NaoPoseEnv",
    "NaoWalkEnv",
    "NaoGotoEnv",
    "NaoJointWalkEnv",
    "NaoCommandWalkEnv",
    "NaoVecEnv",
    "Network",
    "make_vec",
    "data_dir",
    "cli_path",
]


def data_dir() -> Path:
    """The folder whose robots/, presets/ and terrains/ the environments read."""
    return Path(_native.data_dir())


def cli_path() -> Path:
    """The ``gaitlab`` program: ``GAITLAB_BIN``, else the one the wheel carries
    (beside its MuJoCo, which its rpath finds), else one on ``PATH``."""
    import shutil

    if os.environ.get("GAITLAB_BIN"):
        return Path(os.environ["GAITLAB_BIN"])
    shipped = _here / "bin" / "gaitlab"
    if shipped.is_file():
        return shipped
    found = shutil.which("gaitlab")
    if found is None:
        raise FileNotFoundError("no gaitlab program: set GAITLAB_BIN, or install a gaitlab wheel")
    return Path(found)


for _id, _entry in [
    ("gaitlab/NaoPose-v1", "NaoPoseEnv"),
    ("gaitlab/NaoWalk-v1", "NaoWalkEnv"),
    ("gaitlab/NaoGoto-v1", "NaoGotoEnv"),
    # Its time limit is the Rust environment's (the preset's episode_s), not a wrapper's.
    ("gaitlab/NaoJointWalk-v2", "NaoJointWalkEnv"),
    ("gaitlab/NaoCommandWalk-v1", "NaoCommandWalkEnv"),
]:
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=f"gaitlab.envs:{_entry}")
