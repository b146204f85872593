"""`python -m gaitlab.sweep`: a 4-trial grid of the smoke preset on a local Ray."""

import csv
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitlab.sweep import SpecError, load_spec

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "crates" / "gaitlab" / "tests" / "data" / "smoke.toml"


def sweep(*args, timeout=180):
    return subprocess.run([sys.executable, "-m", "gaitlab.sweep", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout)


def test_a_four_trial_sweep_on_local_ray_gathers_four_rows(tmp_path):
    spec = tmp_path / "smoke-sweep.toml"
    spec.write_text(
        f'[sweep]\nname = "smoke"\ntrial_args = ["--robust-trials", "2", "--baseline-trials", "1"]\n'
        f'[grid]\nseed = [0, 1]\npreset = ["{SMOKE}"]\naction_time = [0.15, 0.25]\n'
    )
    started = time.monotonic()
    done = sweep(spec, "--out", tmp_path / "out")
    assert done.returncode == 0, done.stderr
    assert time.monotonic() - started < 180
    with open(tmp_path / "out" / "sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["seed"], r["action_time_s"]) for r in rows] == [
        ("0", "0.15"), ("0", "0.25"), ("1", "0.15"), ("1", "0.25")
    ]
    assert all(r["status"] == "ok" and r["poses_total"] == "12" for r in rows), rows
    assert {r["preset"] for r in rows} == {"smoke"}
    for r in rows:
        assert Path(r["run_dir"], "report.md").is_file()
    table = (tmp_path / "out" / "sweep.md").read_text()
    assert table.startswith("# Sweep: smoke") and table.count("\n| ") == 6  # header, rule, 4 rows
    assert "swept 4 trials" in done.stderr
    # Seeds differ, and a trial is its own run: two seeds' rows are not copies.
    assert rows[0]["run_dir"] != rows[2]["run_dir"]


@pytest.mark.parametrize(
    "text,says",
    [
        ("[grid]\nseed = []\n", "[grid] seed = []: a non-empty list"),
        ("[grid]\nspeed = [1]\n", "'speed' is not one of"),
        ("[grid]\nseed = [0, 0]\n", "a value is given twice"),
        ("[grid]\naction_time = [5.0]\n", "action_time 5.0: an action time is in [0.02, 2] s"),
        ('[sweep]\ntrial_args = ["--seed", "3"]\n[grid]\nseed = [1]\n', "--seed is set by the sweep"),
        ("[sweep]\nname = 'x'\n", "[grid] is missing"),
        ("[grid\n", "not TOML"),
    ],
)
def test_a_bad_spec_is_refused_naming_the_file_and_field(tmp_path, text, says):
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    with pytest.raises(SpecError, match=None) as e:
        load_spec(spec)
    assert says in str(e.value) and str(spec) in str(e.value)
    done = sweep(spec, "--out", tmp_path / "out", timeout=60)
    assert done.returncode == 2 and says in done.stderr
    assert not (tmp_path / "out").exists()
