//! The `tuned` preset's results, pinned: a change of behaviour that moves them fails
//! here, where before only a rerun by hand could see it. The pins are the default
//! matrix kernel's on this project's x86-64 machine (a run is identical for its seed
//! on the same kind of CPU; `--deterministic` gives other, portable results).

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::common;
use common::{absent_dir, assert_ran, gaitlab};

/// The `tuned` reproduction's pose library and fall module (seed 0), and its pins.
fn data(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/tuned")
        .join(file)
}

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A row of Table 3 as pinned: what the walker learned and what its trials measured.
fn walker_digest(w: &Value) -> Value {
    json!({
        "action_time_s": w["action_time_s"],
        "iterations_to_converge": w["iterations_to_converge"],
        "poses_used": w["poses_used"],
        "time_to_goal_s": w["time_to_goal_s"],
        "trials_reached": w["trials_reached"],
        "falls": w["falls"],
        "deviations": w["deviations"],
        "robust_trials": w["robust_trials"],
        "robust_reached": w["robust_reached"],
        "robust_falls": w["robust_falls"],
    })
}

/// Compares `digest` with the pin `file`, which `GAITLAB_WRITE_PIN=1` rewrites (for a
/// change that means to move the results: say so in docs/reproduce.md).
fn assert_pinned(digest: &Value, file: &str) {
    let pinned = data(file);
    if std::env::var_os("GAITLAB_WRITE_PIN").is_some() {
        std::fs::write(
            &pinned,
            serde_json::to_string_pretty(digest).unwrap() + "\n",
        )
        .unwrap();
    }
    assert_eq!(
        *digest,
        read(&pinned),
        "the tuned preset's results moved (pinned in {}); got\n{}",
        pinned.display(),
        serde_json::to_string_pretty(digest).unwrap()
    );
}

/// The 0.15 s walker of the reproduction's first 1 000 steps (its exploration decays
/// over 6 000, so a shorter budget changes nothing before it ends): it first covers
/// the 8 cm at step 700, as docs/reproduce.md's Table 3 says, and keeps what it had
/// found by step 1 000.
#[test]
fn the_tuned_walker_at_0_15_s_converges_at_step_700_as_documented() {
    let out = absent_dir("tuned-0.15");
    let run = gaitlab()
        .args([
            "walk",
            "learn",
            "--preset",
            "tuned",
            "--action-time",
            "0.15",
            "--steps",
            "1000",
            "--robust-trials",
            "10",
            "--json",
        ])
        .arg("--poses")
        .arg(data("poses.toml"))
        .arg("--fall-module")
        .arg(data(""))
        .arg("--out")
        .arg(&*out)
        .output()
        .unwrap();
    assert_ran(&run);
    let summary: Value = serde_json::from_slice(&run.stdout).unwrap();
    let walkers: Vec<Value> = summary["walkers"]
        .as_array()
        .unwrap()
        .iter()
        .map(walker_digest)
        .collect();
    assert_eq!(walkers[0]["iterations_to_converge"], 700);
    assert_pinned(&json!(walkers), "walker_0.15_1000_steps.json");
}

/// The whole `tuned` reproduction (seed 0): the 12 poses, the four walkers and the
/// ablation row, as docs/reproduce.md prints them. About 15-25 minutes on 2 cores:
/// `cargo test --release -p gaitlab --test cli tuned_pinned:: -- --ignored` (`make
/// test-long`). `GAITLAB_PINNED_RUN=DIR` checks a reproduction already in DIR instead.
#[test]
#[ignore = "a full tuned reproduction, 15-25 minutes: make test-long"]
fn the_tuned_reproduction_gives_its_documented_results() {
    let scratch = absent_dir("tuned-reproduce");
    let out = match std::env::var_os("GAITLAB_PINNED_RUN") {
        Some(dir) => PathBuf::from(dir),
        None => {
            let run = gaitlab()
                .args(["reproduce", "--preset", "tuned", "--out"])
                .arg(&*scratch)
                .output()
                .unwrap();
            assert_ran(&run);
            scratch.to_path_buf()
        }
    };
    let poses = read(&out.join("poses/summary.json"));
    let walk = read(&out.join("walk/summary.json"));
    let ablation = read(&out.join("ablation-from-feet/summary.json"));
    let rows = |s: &Value| -> Vec<Value> {
        s["walkers"]
            .as_array()
            .unwrap()
            .iter()
            .map(walker_digest)
            .collect()
    };
    let digest = json!({
        "poses": poses["poses"].as_array().unwrap().iter().map(|p| json!([
            p["id"], p["found"], p["iterations"],
        ])).collect::<Vec<_>>(),
        "walkers": rows(&walk),
        "ablation_from_feet": rows(&ablation),
    });
    assert_pinned(&digest, "reproduce.json");
}
