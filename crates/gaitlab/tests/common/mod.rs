//! What the end-to-end tests of the `gaitlab` binary share.

// Each test file uses a part of this module.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use gait_robot::{JointId, RobotModel};

/// The `gaitlab` binary under test.
pub fn gaitlab() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gaitlab"))
}

/// Fails the test with the command's error output unless it exited with success.
pub fn assert_ran(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The shipped NAO.
pub fn nao() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

/// The tiny preset of the smoke tests.
pub fn smoke_preset() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/smoke.toml")
        .display()
        .to_string()
}

/// Writes the smoke preset to `path` with each `(from, to)` replacement made, failing
/// the test if any `from` is not in it; returns `path`.
pub fn edited_smoke_preset(path: &Path, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(smoke_preset()).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "the smoke preset has no {from:?}");
        text = text.replace(from, to);
    }
    std::fs::write(path, text).unwrap();
    path.to_owned()
}

/// A path in the temporary directory for this test process, with nothing there.
pub fn absent_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitlab-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// An empty directory in the temporary directory for this test process.
pub fn empty_dir(name: &str) -> PathBuf {
    let dir = absent_dir(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The shipped NAO's joint named `name`.
pub fn joint(name: &str) -> JointId {
    static NAO: std::sync::OnceLock<RobotModel> = std::sync::OnceLock::new();
    NAO.get_or_init(nao)
        .joint(name)
        .unwrap_or_else(|| panic!("the NAO has no joint {name}"))
}

/// A pose of the shipped NAO's library: StandInit, found, judged on the right foot.
pub fn stand_pose(id: u8) -> gait_tasks::LibraryPose {
    let robot = nao();
    gait_tasks::LibraryPose {
        id,
        foot: gait_tasks::Side::Right,
        region: gait_tasks::PoseRegion {
            x_cm: [-1.0, 1.0],
            y_cm: [-1.0, 1.0],
        },
        step: None,
        torso_cm: None,
        hand: None,
        found: true,
        iterations: 0,
        zmp_cm: None,
        joint_deg: gait_tasks::LibraryPose::joint_deg_from(&robot, &robot.stand_init),
    }
}

/// `gaitlab poses learn` of the smoke preset's pose 1 into `out`, to run.
pub fn learn_pose_1(out: &Path) -> Command {
    let mut learn = gaitlab();
    learn
        .args([
            "poses",
            "learn",
            "--preset",
            &smoke_preset(),
            "--pose",
            "1",
            "--out",
        ])
        .arg(out);
    learn
}

/// The replay data a page carries (the text of its `#replay` element).
pub fn replay_text(page: &str) -> &str {
    gait_runs::replay::page_data(page).expect("the data element")
}

/// The replay data a page carries, parsed.
pub fn replay_of(page: &str) -> serde_json::Value {
    serde_json::from_str(replay_text(page)).unwrap()
}
