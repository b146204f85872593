//! `scripts/install.sh` (what `make install PREFIX=DIR` runs): the installed
//! program runs from any directory, with its robots, presets and MuJoCo
//! taken from the prefix, not from the source tree.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{absent_dir, assert_ran, empty_dir};

fn source_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// The installed program, run in `cwd` with nothing in the environment
/// pointing at the tree.
fn installed(prefix: &Path, cwd: &Path) -> Command {
    let mut cmd = Command::new(prefix.join("bin/gaitlab"));
    cmd.current_dir(cwd)
        .env_remove("GAITLAB_DATA")
        .env_remove("LD_LIBRARY_PATH");
    cmd
}

/// `scripts/install.sh PREFIX` with the program under test.
fn install_into(prefix: &Path) -> std::process::Output {
    Command::new("bash")
        .arg(source_root().join("scripts/install.sh"))
        .arg(prefix)
        .arg(env!("CARGO_BIN_EXE_gaitlab"))
        .output()
        .unwrap()
}

#[test]
fn an_installed_gaitlab_runs_from_anywhere_on_its_own_files() {
    let prefix = absent_dir("prefix");
    let elsewhere = empty_dir("elsewhere");
    let install = install_into(&prefix);
    assert_ran(&install);
    let said = String::from_utf8_lossy(&install.stdout);
    assert!(said.contains("installed gaitlab into"), "{said}");
    let prefix = prefix.canonicalize().unwrap();

    // Where it finds things.
    let info = installed(&prefix, &elsewhere)
        .args(["info", "--json"])
        .output()
        .unwrap();
    assert_ran(&info);
    let info: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    let share = prefix.join("share/gaitlab");
    assert_eq!(info["data_dir"], share.display().to_string(), "{info}");
    assert_eq!(info["data_source"], "installed beside the program");
    assert_eq!(
        info["robot"],
        share.join("robots/nao/nao.toml").display().to_string()
    );
    let lib = info["mujoco_library"].as_str().unwrap_or_default();
    assert!(
        lib.starts_with(&prefix.join("lib").display().to_string()),
        "MuJoCo from {lib}"
    );
    for p in ["gait", "paper", "tuned"] {
        assert!(
            info["presets"].as_array().unwrap().iter().any(|v| v == p),
            "{info}"
        );
    }
    for t in ["flat", "ramp-up-4", "bumps-1cm", "friction-0.3"] {
        assert!(
            info["terrains"].as_array().unwrap().iter().any(|v| v == t),
            "{info}"
        );
    }

    // It stands, walks the baseline on a shipped terrain by name, and learns a
    // pose with a preset of this directory that extends a shipped one by name.
    assert_ran(
        &installed(&prefix, &elsewhere)
            .args(["stand", "--seconds", "0.5"])
            .output()
            .unwrap(),
    );
    assert_ran(
        &installed(&prefix, &elsewhere)
            .args(["eval", "baseline:normal", "--trials", "1", "--seconds", "1"])
            .args(["--terrain", "ramp-up-4"])
            .output()
            .unwrap(),
    );
    let smoke = std::fs::read_to_string(source_root().join("crates/gaitlab/tests/data/smoke.toml"))
        .unwrap();
    std::fs::write(
        elsewhere.join("smoke.toml"),
        format!("extends = \"paper\"\n{smoke}"),
    )
    .unwrap();
    let learn = installed(&prefix, &elsewhere)
        .args([
            "poses",
            "learn",
            "--preset",
            "smoke.toml",
            "--pose",
            "1",
            "--out",
            "run",
        ])
        .output()
        .unwrap();
    assert_ran(&learn);
    assert!(elsewhere.join("run/poses.toml").is_file());
    let config = std::fs::read_to_string(elsewhere.join("run/config.toml")).unwrap();
    assert!(config.contains("preset = \"smoke\""), "{config}");

    // Installing again over it replaces the files in place.
    assert_ran(&install_into(&prefix));
    let left: Vec<_> = walk(&prefix)
        .into_iter()
        .filter(|p| p.to_string_lossy().contains(".gaitlab-install"))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    let _ = std::fs::remove_dir_all(prefix);
    let _ = std::fs::remove_dir_all(elsewhere);
}

#[test]
fn an_install_without_a_prefix_is_refused() {
    let out = Command::new("bash")
        .arg(source_root().join("scripts/install.sh"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("usage: scripts/install.sh PREFIX"));
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut all = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() && !path.is_symlink() {
            all.extend(walk(&path));
        }
        all.push(path);
    }
    all
}
