//! A finished run on a read-only file system: read back, nothing written.
//! The read-only mount is a bind mount in a user and mount namespace of the
//! test's own (`unshare -rm`), which needs no privileges.

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

use common::{absent_dir, assert_ran, empty_dir, learn_pose_1, smoke_preset};

/// Every file below `dir` with its bytes.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut all = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            all.extend(contents(&path));
        } else {
            all.insert(path.display().to_string(), std::fs::read(&path).unwrap());
        }
    }
    all
}

/// `gaitlab poses learn` of the smoke preset's pose 1 into `out`, with `out`
/// mounted read-only for the command.
fn learn_read_only(out: &Path) -> Output {
    let script = format!(
        "mount --bind -o ro '{dir}' '{dir}' && exec '{bin}' poses learn --preset '{preset}' --pose 1 --out '{dir}'",
        dir = out.display(),
        bin = env!("CARGO_BIN_EXE_gaitlab"),
        preset = smoke_preset(),
    );
    Command::new("unshare")
        .args(["-rm", "sh", "-c", &script])
        .output()
        .unwrap()
}

#[test]
fn a_finished_run_reads_back_on_a_read_only_file_system_and_writes_nothing() {
    let out = absent_dir("read-only");
    assert_ran(&learn_pose_1(&out).output().unwrap());
    let before = contents(&out);
    let again = learn_read_only(&out);
    assert_ran(&again);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        err.contains("read-only file system: its files were read and kept"),
        "{err}"
    );
    let said = String::from_utf8_lossy(&again.stdout);
    assert!(said.contains("poses found"), "{said}");
    assert!(contents(&out) == before, "the run directory changed");
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn a_read_only_finished_run_does_not_say_it_wrote_the_files_it_kept() {
    let out = absent_dir("read-only-said");
    assert_ran(&learn_pose_1(&out).output().unwrap());
    let again = learn_read_only(&out);
    assert_ran(&again);
    let said = String::from_utf8_lossy(&again.stdout);
    assert!(
        said.contains("read back (read-only file system, nothing written):")
            && !said.contains("wrote"),
        "{said}"
    );
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn a_new_run_on_a_read_only_file_system_is_an_error_naming_the_file() {
    let out = empty_dir("read-only-new");
    let run = learn_read_only(&out);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(
        err.contains("Read-only file system") && err.contains("config.toml"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
    let _ = std::fs::remove_dir_all(out);
}
