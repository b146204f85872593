"""Sweeps on Ray: every combination of a grid, each one a ``gaitlab reproduce``
run, gathered into one table.

    python -m gaitlab.sweep SPEC.toml [--out DIR] [--address ADDRESS]

The spec (paths in it are relative to its own folder)::

    [sweep]
    name = "seeds"                 # the table's title; out defaults to runs/sweep-NAME
    trial_args = ["--robust-trials", "10"]   # more flags for each reproduce
    cpus_per_trial = 1

    [grid]                         # every combination is one trial
    seed = [0, 1, 2]
    preset = ["tuned"]             # shipped names or preset files
    action_time = [0.15, 0.25]     # optional: each trial's walker action time
    robot = ["nao"]                # optional: robots by name or file

Ray runs the trials: on a local Ray started for the sweep, or on the cluster at
``--address`` or ``RAY_ADDRESS`` (docs/scale.md). Each trial writes its run
directory under ``DIR/trials/`` on the machine that ran it, and sends back its
rows. The table goes to ``DIR/sweep.csv``, ``DIR/sweep.md`` and
``DIR/sweep.json``. A sweep run again resumes: finished trials are read back by
gaitlab, not run again.
"""

from __future__ import annotations

import argparse
import csv
import io
import itertools
import json
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import gaitlab

GRID_KEYS = ("seed", "preset", "action_time", "robot")
COLUMNS = [
    "trial", "seed", "preset", "robot", "action_time_s", "status", "poses_found",
    "poses_total", "reached", "trials_reached", "trials", "time_to_goal_s",
    "speed_cm_s", "falls", "robust_reached", "robust_trials", "robust_falls",
    "wall_s", "run_dir",
]


class SpecError(ValueError):
    """A sweep spec that cannot run, naming the file, the field and the value."""


def load_spec(path: Path) -> dict:
    try:
        spec = tomllib.loads(path.read_text())
    except OSError as e:
        raise SpecError(f"{path}: cannot read it ({e.strerror})") from e
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: not TOML ({e})") from e
    sweep, grid = spec.get("sweep", {}), spec.get("grid")
    for key in set(spec) - {"sweep", "grid"}:
        raise SpecError(f"{path}: unknown table [{key}] (a spec has [sweep] and [grid])")
    for key in set(sweep) - {"name", "out", "trial_args", "cpus_per_trial"}:
        raise SpecError(f"{path}: [sweep] has no field {key!r}")
    if not isinstance(grid, dict) or not grid:
        raise SpecError(f"{path}: [grid] is missing: it lists the values to sweep")
    for key, values in grid.items():
        if key not in GRID_KEYS:
            raise SpecError(f"{path}: [grid] {key!r} is not one of {', '.join(GRID_KEYS)}")
        if not isinstance(values, list) or not values:
            raise SpecError(f"{path}: [grid] {key} = {values!r}: a non-empty list")
        if len(set(map(str, values))) != len(values):
            raise SpecError(f"{path}: [grid] {key} = {values!r}: a value is given twice")
    for s in grid.get("seed", [0]):
        if not isinstance(s, int) or not 0 <= s < 2**63:
            raise SpecError(f"{path}: [grid] seed {s!r}: a whole number from 0")
    # gait_tasks::check_action_time's rule, checked before any run starts.
    for t in grid.get("action_time", []):
        if not isinstance(t, (int, float)) or not 0.02 <= t <= 2:
            raise SpecError(f"{path}: [grid] action_time {t!r}: an action time is in [0.02, 2] s")
    args = sweep.get("trial_args", [])
    if not isinstance(args, list) or not all(isinstance(a, str) for a in args):
        raise SpecError(f"{path}: [sweep] trial_args {args!r}: a list of strings")
    for flag in ("--out", "--seed", "--preset", "--robot"):
        if flag in args:
            raise SpecError(f"{path}: [sweep] trial_args: {flag} is set by the sweep")
    cpus = sweep.get("cpus_per_trial", 1)
    if not isinstance(cpus, (int, float)) or not 0 < cpus <= 256:
        raise SpecError(f"{path}: [sweep] cpus_per_trial {cpus!r}: from 0 to 256")
    name = str(sweep.get("name", path.stem))
    return {"name": name, "out": sweep.get("out"), "trial_args": args, "cpus": cpus, "grid": grid}


def resolve(value: str, base: Path) -> str:
    """A preset or robot: a name stays a name, a path is made absolute."""
    p = Path(value)
    if p.suffix or len(p.parts) > 1:
        return str((base / p).resolve())
    return value


def trials(spec: dict, spec_dir: Path, out: Path) -> list[dict]:
    grid = spec["grid"]
    keys = [k for k in GRID_KEYS if k in grid]
    rows = []
    for k, combo in enumerate(itertools.product(*(grid[key] for key in keys))):
        t = dict(zip(keys, combo))
        t.setdefault("seed", 0)
        t.setdefault("preset", "paper")
        t.setdefault("robot", "nao")
        preset = resolve(str(t["preset"]), spec_dir)
        label = Path(str(t["preset"])).stem
        name = f"{k:03d}-{label}-seed{t['seed']}"
        if "action_time" in t:
            name += f"-at{t['action_time']}"
        if "robot" in grid:
            name += f"-{Path(str(t['robot'])).stem}"
        rows.append({
            "trial": k,
            "seed": t["seed"],
            "preset": label,
            "preset_ref": preset,
            "robot": resolve(str(t["robot"]), spec_dir),
            "action_time_s": t.get("action_time"),
            "run_dir": str(out / "trials" / name),
            "args": spec["trial_args"],
        })
    return rows


def run_trial(trial: dict) -> list[dict]:
    """One trial on a worker: the reproduce run, then its summaries as rows."""
    out = Path(trial["run_dir"])
    out.parent.mkdir(parents=True, exist_ok=True)
    preset = trial["preset_ref"]
    if trial["action_time_s"] is not None:
        # The preset with one action time: a preset file of its own that extends it.
        overlay = out.parent / f"{out.name}.toml"
        overlay.write_text(
            f"extends = {json.dumps(preset)}\n[walk_learning]\n"
            f"action_times_s = [{trial['action_time_s']}]\n"
        )
        preset = str(overlay)
    cmd = [str(gaitlab.cli_path()), "--robot", trial["robot"], "reproduce",
           "--preset", preset, "--seed", str(trial["seed"]), "--out", str(out), *trial["args"]]
    started = time.monotonic()
    done = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - started
    base = {k: trial[k] for k in ("trial", "seed", "preset", "robot", "run_dir")}
    base["robot"] = Path(trial["robot"]).stem
    if done.returncode != 0:
        tail = done.stderr.strip().splitlines()[-3:]
        return [{**base, "action_time_s": trial["action_time_s"], "wall_s": wall,
                 "status": "failed: " + " | ".join(tail)}]
    poses = json.loads((out / "poses" / "summary.json").read_text())
    walk = json.loads((out / "walk" / "summary.json").read_text())
    found = sum(1 for p in poses["poses"] if p["found"])
    rows = []
    for w in walk["walkers"]:
        rows.append({
            **base, "action_time_s": w["action_time_s"], "status": "ok",
            "poses_found": found, "poses_total": len(poses["poses"]),
            "reached": w["reached"], "trials_reached": w["trials_reached"],
            "trials": w["trials"], "time_to_goal_s": w["time_to_goal_s"],
            "speed_cm_s": w["trial_goal_speed_cm_s"] or w["trial_speed_cm_s"],
            "falls": w["falls"], "robust_reached": w["robust_reached"],
            "robust_trials": w["robust_trials"], "robust_falls": w["robust_falls"],
            "wall_s": wall,
        })
    return rows


def markdown(title: str, rows: list[dict]) -> str:
    def cell(v):
        if v is None:
            return "-"
        if isinstance(v, float):
            return f"{v:.3g}"
        return str(v).replace("|", "\\|")

    cols = [c for c in COLUMNS if c != "run_dir"]
    lines = [f"# Sweep: {title}", "", "| " + " | ".join(cols) + " |",
             "|" + " --- |" * len(cols)]
    lines += ["| " + " | ".join(cell(r.get(c)) for c in cols) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write_atomic(path: Path, text: str) -> None:
    part = path.with_name(f".{path.name}.{os.getpid()}.part")
    part.write_text(text)
    part.replace(path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m gaitlab.sweep", description=__doc__.split("\n\n")[0])
    parser.add_argument("spec", type=Path, help="the sweep's TOML")
    parser.add_argument("--out", type=Path, help="the sweep's folder (default: the spec's out, or runs/sweep-NAME)")
    parser.add_argument("--address", help="a Ray cluster (default: RAY_ADDRESS, else a local Ray)")
    args = parser.parse_args(argv)
    try:
        spec = load_spec(args.spec)
    except SpecError as e:
        print(f"gaitlab.sweep: error: {e}", file=sys.stderr)
        return 2
    spec_dir = args.spec.resolve().parent
    out = (args.out or (spec_dir / spec["out"] if spec["out"] else Path("runs") / f"sweep-{spec['name']}")).resolve()
    todo = trials(spec, spec_dir, out)
    out.mkdir(parents=True, exist_ok=True)

    import ray  # imported here: the spec is checked without it

    address = args.address or os.environ.get("RAY_ADDRESS")
    # Workers import gaitlab to run a trial, which finds its program and data.
    ray.init(address=address, include_dashboard=False, log_to_driver=False)
    where = f"the Ray cluster at {address}" if address else "a local Ray"
    print(f"sweep {spec['name']}: {len(todo)} trials on {where}, into {out}", file=sys.stderr)
    remote = ray.remote(num_cpus=spec["cpus"])(run_trial)
    pending = {remote.remote(t): t for t in todo}
    rows, started = [], time.monotonic()
    while pending:
        [ready], _ = ray.wait(list(pending), num_returns=1)
        trial = pending.pop(ready)
        got = ray.get(ready)
        rows.extend(got)
        status = got[0]["status"] if got else "no rows"
        print(f"  trial {len(todo) - len(pending)}/{len(todo)} ({Path(trial['run_dir']).name}): "
              f"{status}, {got[0].get('wall_s', 0):.1f} s", file=sys.stderr)
    ray.shutdown()
    rows.sort(key=lambda r: (r["trial"], r.get("action_time_s") or 0))
    table = io.StringIO(newline="")
    w = csv.DictWriter(table, fieldnames=COLUMNS, extrasaction="ignore")
    w.writeheader()
    w.writerows(rows)
    write_atomic(out / "sweep.csv", table.getvalue())
    write_atomic(out / "sweep.md", markdown(spec["name"], rows))
    write_atomic(out / "sweep.json", json.dumps(rows, indent=2))
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"swept {len(todo)} trials in {time.monotonic() - started:.1f} s "
          f"({len(failed)} failed); wrote {out}/sweep.csv, sweep.md, sweep.json "
          f"and the run directories in {out}/trials/", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
