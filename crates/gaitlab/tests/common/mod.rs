//! What the end-to-end tests of the `gaitlab` binary share.

// Each test file uses a part of this module.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use gait_runs::prelude::{JointId, RobotModel};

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
    gait_runs::load_robot(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

/// The tiny preset of the smoke tests.
pub fn smoke_preset() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/smoke.toml")
        .display()
        .to_string()
}

/// The smallest `walk continuous` preset that learns at all (shared with the
/// Python tests).
pub fn tiny_joint_walk_preset() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny_joint_walk.toml")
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

/// A scratch path of one test, `name` inside a fresh directory of the temporary
/// directory. The directory and all in it are removed when this is dropped, unless the
/// test is failing: then they are kept for a look and the path is printed.
pub struct TestDir {
    root: Option<tempfile::TempDir>,
    path: PathBuf,
}

impl TestDir {
    fn new(name: &str) -> TestDir {
        let root = tempfile::Builder::new()
            .prefix(&format!("gaitlab-test-{name}-"))
            .tempdir()
            .unwrap();
        let path = root.path().join(name);
        TestDir {
            root: Some(root),
            path,
        }
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        if std::thread::panicking()
            && let Some(root) = self.root.take()
        {
            eprintln!("kept for a look: {}", root.keep().display());
        }
    }
}

impl std::ops::Deref for TestDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for TestDir {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<std::ffi::OsStr> for TestDir {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.path.as_os_str()
    }
}

/// A path of this test's own, with nothing there (see [`TestDir`]).
pub fn absent_dir(name: &str) -> TestDir {
    TestDir::new(name)
}

/// An empty directory of this test's own (see [`TestDir`]).
pub fn empty_dir(name: &str) -> TestDir {
    let dir = TestDir::new(name);
    std::fs::create_dir(&dir.path).unwrap();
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
pub fn stand_pose(id: u8) -> gait_runs::prelude::LibraryPose {
    let robot = nao();
    gait_runs::prelude::LibraryPose {
        id,
        foot: gait_runs::prelude::Side::Right,
        region: gait_runs::prelude::PoseRegion {
            x_cm: [-1.0, 1.0],
            y_cm: [-1.0, 1.0],
        },
        step: None,
        torso_cm: None,
        hand: None,
        found: true,
        iterations: 0,
        zmp_cm: None,
        joint_deg: gait_runs::prelude::LibraryPose::joint_deg_from(&robot, &robot.stand_init),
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
