"""`gaitlab export`: learned networks as ONNX, run by onnxruntime, against
gaitlab's own evaluation of the same networks."""

import subprocess

import numpy as np
import onnxruntime
import pytest

import gaitlab
from cli import GAITLAB, TEST_DATA, gaitlab_cli

SMOKE = TEST_DATA / "smoke.toml"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A smoke pose run (with its fall module) and a smoke walker on its library."""
    root = tmp_path_factory.mktemp("runs")
    gaitlab_cli("poses", "learn", "--preset", SMOKE, "--pose", "1", "--out", root / "poses")
    gaitlab_cli("walk", "learn", "--poses", root / "poses" / "poses.toml", "--preset", SMOKE,
                "--action-time", "0.15", "--out", root / "walk")
    return root


@pytest.mark.parametrize(
    "folder,network,output,inputs",
    [
        ("poses/pose-01", "q_network.safetensors", "q", 4),
        ("walk/at-0.15", "walker.safetensors", "q", 11),
        ("poses/fall", "fall_module.safetensors", "p_standing", 10),
    ],
    ids=["pose", "walker", "fall-module"],
)
def test_an_exported_network_gives_gaitlabs_outputs_in_onnxruntime(
    runs, tmp_path, folder, network, output, inputs
):
    model = tmp_path / "net.onnx"
    said = gaitlab_cli("export", runs / folder, "--out", model).stdout
    assert f"{inputs} inputs" in said and model.is_file()
    session = onnxruntime.InferenceSession(str(model), providers=["CPUExecutionProvider"])
    (state,) = session.get_inputs()
    assert state.name == "state" and state.shape[1] == inputs
    assert [o.name for o in session.get_outputs()] == [output]
    states = np.random.default_rng(0).uniform(-3.0, 3.0, (1000, inputs)).astype(np.float32)
    (onnx_out,) = session.run(None, {"state": states})
    ours = gaitlab.Network(str(runs / folder / network)).predict(states)
    assert onnx_out.shape == ours.shape == (1000, ours.shape[1])
    assert np.max(np.abs(onnx_out - ours)) <= 1e-5


def test_export_refuses_what_it_cannot_write(runs, tmp_path):
    bad = subprocess.run([str(GAITLAB), "export", runs / "poses", "--out", tmp_path / "x.onnx"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "holds no network" in bad.stderr
    bad = subprocess.run([str(GAITLAB), "export", runs / "poses" / "pose-01", "--out", tmp_path / "x.txt"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and ".onnx" in bad.stderr
    assert not (tmp_path / "x.onnx").exists() and not (tmp_path / "x.txt").exists()
