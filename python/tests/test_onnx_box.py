"""`gaitlab export walker:DIR` of a continuous walker: the ONNX graph, run by
onnxruntime, gives the actions gaitlab's own policy gives (the spec's `checks`,
written by the Rust side at export), inside the spec's box."""

import json
from pathlib import Path

import numpy as np
import onnxruntime
import pytest

from cli import gaitlab_cli

# The smallest `walk continuous` that learns at all, shared with the Rust tests.
TINY = Path(__file__).resolve().parents[2] / "crates" / "gaitlab" / "tests" / "data" / "tiny_joint_walk.toml"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """A tiny continuous walker, exported: (the ONNX session, its spec)."""
    root = tmp_path_factory.mktemp("onnx_box")
    preset = root / "tiny.toml"
    preset.write_text(TINY.read_text())
    gaitlab_cli("walk", "continuous", "--preset", preset, "--out", root / "run")
    model = root / "walker.onnx"
    said = gaitlab_cli("export", f"walker:{root / 'run'}", "--out", model).stdout
    assert "walker.spec.json" in said
    spec = json.loads((root / "walker.spec.json").read_text())
    session = onnxruntime.InferenceSession(str(model), providers=["CPUExecutionProvider"])
    return session, spec


def test_the_graph_has_the_spec_s_inputs_and_outputs(exported):
    session, spec = exported
    (inp,) = session.get_inputs()
    (out,) = session.get_outputs()
    n, m = spec["input"]["shape"][1], spec["output"]["shape"][1]
    assert (inp.name, inp.shape[1]) == ("observation", n) == (spec["input"]["name"], n)
    assert (out.name, out.shape[1]) == ("action", m) == (spec["output"]["name"], m)
    assert len(spec["observation"]) == n and len(spec["action"]) == m


def test_onnxruntime_gives_gaitlab_s_actions_for_the_spec_s_checks(exported):
    session, spec = exported
    observations = np.array([c["observation"] for c in spec["checks"]], dtype=np.float32)
    want = np.array([c["action"] for c in spec["checks"]], dtype=np.float32)
    (got,) = session.run(None, {"observation": observations})
    assert got.shape == want.shape
    assert np.max(np.abs(got - want)) <= 1e-5
    # One row at a time gives what the batch gives.
    for row, action in zip(observations, got):
        (alone,) = session.run(None, {"observation": row[None, :]})
        assert np.max(np.abs(alone[0] - action)) <= 1e-6


def test_the_normalised_observation_is_clipped_and_the_action_stays_in_its_box(exported):
    session, spec = exported
    checks = spec["checks"]
    # checks[0] is the normaliser's mean, checks[3] 30 standard deviations off it:
    # 15 and 20 deviations off are both clipped to 10 (OBS_CLIP), one action.
    mean = np.array(checks[0]["observation"], dtype=np.float32)
    off = np.array(checks[3]["observation"], dtype=np.float32) - mean
    far = np.stack([mean + off / 2, mean + off * 2 / 3])
    (a,) = session.run(None, {"observation": far})
    assert np.array_equal(a[0], a[1])
    low = np.array([c["low"] for c in spec["action"]], dtype=np.float32)
    high = np.array([c["high"] for c in spec["action"]], dtype=np.float32)
    rng = np.random.default_rng(0)
    wild = (mean + rng.normal(0.0, 1.0, (500, mean.size)) * off).astype(np.float32)
    (a,) = session.run(None, {"observation": wild})
    assert np.all(a >= low) and np.all(a <= high)
