"""The gaitlab program the Python tests drive: the debug build that `cargo test`
makes in `make test` before pytest runs."""

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GAITLAB = ROOT / "target" / "debug" / "gaitlab"
TEST_DATA = ROOT / "crates" / "gaitlab" / "tests" / "data"


def gaitlab_cli(*args):
    """Runs ``gaitlab ARGS``; fails the test, with its error output, unless it exits 0."""
    assert GAITLAB.is_file(), f"{GAITLAB} is missing: `make test` builds it before pytest"
    done = subprocess.run([str(GAITLAB), *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done
