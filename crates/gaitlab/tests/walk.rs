//! `gaitlab walk learn`: which poses of a library level 2 acts on.

use std::path::{Path, PathBuf};

use gait_runs::prelude::{LibraryPose, PoseLibrary, PoseRegion, Side};

use crate::common;
use common::{TestDir, assert_ran, edited_smoke_preset, empty_dir, gaitlab, joint, nao};

/// A library of three StandInit variants; `found[i]` marks pose `i + 1` as found.
fn library(found: [bool; 3]) -> PoseLibrary {
    let robot = nao();
    let pose = found
        .iter()
        .enumerate()
        .map(|(i, &found)| {
            let mut t = robot.stand_init;
            t[joint("LAnklePitch")] += (i as f64).to_radians();
            LibraryPose {
                id: i as u8 + 1,
                foot: Side::Right,
                region: PoseRegion {
                    x_cm: [-1.0, 1.0],
                    y_cm: [-1.0, 1.0],
                },
                step: None,
                torso_cm: None,
                hand: None,
                found,
                iterations: 10,
                zmp_cm: None,
                joint_deg: LibraryPose::joint_deg_from(&robot, &t),
            }
        })
        .collect();
    PoseLibrary {
        robot: robot.name.clone(),
        preset: "test".into(),
        pose,
        mirrored: false,
    }
}

/// A scratch directory named `name` holding `poses.toml`, the library of `found`.
fn with_library(name: &str, found: [bool; 3]) -> (TestDir, PathBuf) {
    let dir = empty_dir(name);
    let lib = dir.join("poses.toml");
    library(found).save(&lib).unwrap();
    (dir, lib)
}

/// The smoke preset, with level 2 restricted to found poses.
fn found_only_preset(dir: &Path) -> PathBuf {
    edited_smoke_preset(
        &dir.join("found-only.toml"),
        &[("use_unfound_poses = true", "use_unfound_poses = false")],
    )
}

fn walk_learn(dir: &Path, lib: &Path, preset: &Path, out: &Path) -> std::process::Output {
    gaitlab()
        .args([
            "walk",
            "learn",
            "--action-time",
            "0.15",
            "--robust-trials",
            "1",
        ])
        .arg("--poses")
        .arg(lib)
        .arg("--preset")
        .arg(preset)
        .arg("--out")
        .arg(out)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn level_2_acts_on_found_poses_only() {
    let (dir, lib) = with_library("walk-found-only", [true, false, true]);
    let out = dir.join("run");
    let run = walk_learn(&dir, &lib, &found_only_preset(&dir), &out);
    assert_ran(&run);
    let used = PoseLibrary::load(&out.join("poses.toml"), &nao()).unwrap();
    let ids: Vec<u8> = used.pose.iter().map(|p| p.id).collect();
    assert_eq!(ids, [1, 3]);
    assert!(String::from_utf8_lossy(&run.stderr).contains("left out: [2]"));
}

#[test]
fn a_library_without_found_poses_is_refused_before_anything_is_written() {
    let (dir, lib) = with_library("walk-none-found", [false; 3]);
    let out = dir.join("run");
    let run = walk_learn(&dir, &lib, &found_only_preset(&dir), &out);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("poses.toml") && err.contains("use_unfound_poses"),
        "{err}"
    );
    assert!(!out.exists());
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `gaitlab eval walker:DIR` with the settings of `walk learn`'s trials of 5 s, and the
/// wall `wall` if given: its JSON report of one trial.
fn eval_one_trial(
    dir: &Path,
    walker: &Path,
    preset: &Path,
    wall: Option<&str>,
) -> serde_json::Value {
    let mut cmd = gaitlab();
    cmd.arg("eval")
        .arg(format!("walker:{}", walker.display()))
        .args(["--trials", "1", "--perturb-deg", "0", "--json", "--preset"])
        .arg(preset)
        .current_dir(dir);
    if let Some(w) = wall {
        cmd.args(["--wall-distance", w]);
    }
    let run = cmd.output().unwrap();
    assert_ran(&run);
    serde_json::from_slice(&run.stdout).unwrap()
}

#[test]
fn eval_tries_a_walker_before_the_wall_it_was_trained_with() {
    let (dir, lib) = with_library("walk-eval-wall", [true; 3]);
    let out = dir.join("run");
    let preset = found_only_preset(&dir);
    assert_ran(&walk_learn(&dir, &lib, &preset, &out));
    let walker = out.join("at-0.15");
    assert_eq!(
        read_json(&walker.join("walker_run.json"))["wall_distance_m"],
        0.5
    );
    // By default, eval repeats the run's own first trial of 5 s, before its wall.
    let own = read_json(&walker.join("trials.json"));
    assert_eq!(own["wall_distance_m"], 0.5, "{own}");
    let again = eval_one_trial(&dir, &walker, &preset, None);
    assert_eq!(again["wall_distance_m"], 0.5, "{again}");
    assert_eq!(again["rows"][0], own["rows"][0]);
    // `--wall-distance` still moves it.
    let moved = eval_one_trial(&dir, &walker, &preset, Some("0.7"));
    assert_eq!(moved["wall_distance_m"], 0.7, "{moved}");
    // Its cycle: the share a loop must carry is refused out of (0, 1], naming the flag,
    // before anything is written; the cycle says how it was found.
    let cycle = |share: &str| {
        gaitlab()
            .args([
                "walk",
                "cycle",
                "--seconds",
                "6",
                "--json",
                "--min-loop-share",
                share,
            ])
            .arg(&walker)
            .output()
            .unwrap()
    };
    let refused = cycle("0");
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("--min-loop-share 0"), "{err}");
    assert!(!walker.join("cycle.json").exists());
    let found = cycle("0.5");
    assert_ran(&found);
    let found: serde_json::Value = serde_json::from_slice(&found.stdout).unwrap();
    assert_eq!(read_json(&walker.join("cycle.json")), found);
    // A walker of standing poses holds one of them: a period, which the file marks by
    // leaving the method out.
    assert!(found.get("method").is_none(), "{found}");
    assert!(found["repeat_share"].as_f64().unwrap() >= 0.8, "{found}");
    // The randomised verify from the poses this walker commands before each pose:
    // refused without --trials, naming the flag; with them, it says whose gait it
    // follows.
    let verify = |extra: &[&str]| {
        gaitlab()
            .args(["poses", "verify"])
            .arg(&lib)
            .arg("--preset")
            .arg(&preset)
            .args(extra)
            .arg("--after")
            .arg(&walker)
            .output()
            .unwrap()
    };
    let refused = verify(&[]);
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("--after") && err.contains("--trials"), "{err}");
    let ran = verify(&["--trials", "2", "--hold", "1"]);
    let out = String::from_utf8_lossy(&ran.stdout);
    assert!(
        out.contains("odd trials from the poses each pose follows in"),
        "{out}\n{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    assert!(out.contains("of 3 poses hold in at least"), "{out}");
}

#[test]
fn action_times_that_would_share_a_folder_are_refused_or_kept_apart() {
    let (dir, lib) = with_library("walk-twice", [true; 3]);
    let out = dir.join("run");
    let run = gaitlab()
        .args(["walk", "learn", "--action-time", "0.15,0.15", "--poses"])
        .arg(&lib)
        .args(["--preset", &common::smoke_preset(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("0.15") && err.contains("twice"), "{err}");
    assert!(!out.exists());
    // Two values that round alike keep their own folders, named by the exact value.
    let run = gaitlab()
        .args([
            "walk",
            "learn",
            "--action-time",
            "0.102,0.104",
            "--robust-trials",
            "1",
        ])
        .arg("--poses")
        .arg(&lib)
        .args(["--preset", &common::smoke_preset(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&run);
    for t in ["0.102", "0.104"] {
        let walker: serde_json::Value = read_json(&out.join(format!("at-{t}/walker_run.json")));
        assert_eq!(walker["result"]["action_time_s"].to_string(), t);
    }
}

#[test]
fn a_bad_action_time_is_named_by_where_it_came_from() {
    let (dir, lib) = with_library("walk-source", [true; 3]);
    let preset = edited_smoke_preset(
        &dir.join("slow.toml"),
        &[(
            "action_times_s = [0.15, 0.25]",
            "action_times_s = [0.15, 5.0]",
        )],
    );
    let from_preset = gaitlab()
        .args(["walk", "learn", "--poses"])
        .arg(&lib)
        .arg("--preset")
        .arg(&preset)
        .arg("--out")
        .arg(dir.join("a"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&from_preset.stderr);
    assert!(
        !from_preset.status.success() && err.contains("walk_learning.action_times_s"),
        "{err}"
    );
    assert!(!err.contains("--action-time"), "{err}");
    let from_flag = gaitlab()
        .args(["walk", "learn", "--action-time", "5", "--poses"])
        .arg(&lib)
        .arg("--out")
        .arg(dir.join("b"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&from_flag.stderr);
    assert!(
        !from_flag.status.success() && err.contains("--action-time"),
        "{err}"
    );
}

#[test]
fn a_walk_run_resumed_over_edited_poses_is_refused_naming_them() {
    let (dir, lib) = with_library("walk-edited-poses", [true; 3]);
    let out = dir.join("run");
    let preset = PathBuf::from(common::smoke_preset());
    assert_ran(&walk_learn(&dir, &lib, &preset, &out));
    let read = |file: &str| std::fs::read_to_string(out.join(file)).unwrap();
    let files = ["config.toml", "poses.toml", "at-0.15/trials.json"];
    // The same poses by another spelling of the same paths resume (read back).
    let respelled = walk_learn(&dir, Path::new("./poses.toml"), &preset, Path::new("run"));
    assert_ran(&respelled);
    let kept = files.map(read);

    // Edited after the walker learned on them: refused, the file and the pose named,
    // nothing written.
    let mut edited = library([true; 3]);
    *edited.pose[1].joint_deg.get_mut("LKneePitch").unwrap() += 5.0;
    edited.save(&lib).unwrap();
    let run = walk_learn(&dir, &lib, &preset, &out);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("poses differs")
            && err.contains(&lib.display().to_string())
            && err.contains("pose 2: LKneePitch"),
        "{err}"
    );
    for (file, before) in files.iter().zip(&kept) {
        assert!(read(file) == *before, "{file} was written");
    }
}

#[test]
fn one_row_of_the_sweep_learned_alone_is_the_sweeps_walker() {
    let (dir, lib) = with_library("walk-one-row", [true; 3]);
    let learn = |times: &str, out: &str| {
        let run = gaitlab()
            .args([
                "walk",
                "learn",
                "--robust-trials",
                "1",
                "--action-time",
                times,
            ])
            .arg("--poses")
            .arg(&lib)
            .args(["--preset", &common::smoke_preset(), "--out", out])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert_ran(&run);
    };
    // The smoke preset's sweep is 0.15 and 0.25 s.
    learn("0.15,0.25", "sweep");
    learn("0.25", "alone");
    learn("0.25,0.15", "reversed");
    let file =
        |run: &str, name: &str| std::fs::read(dir.join(run).join("at-0.25").join(name)).unwrap();
    let net = "walker.safetensors";
    assert!(file("alone", net) == file("sweep", net));
    assert!(file("reversed", net) == file("sweep", net));
    // The same trials (the file names its walker's folder).
    let trials = |run: &str| {
        let mut t: serde_json::Value = serde_json::from_slice(&file(run, "trials.json")).unwrap();
        t.as_object_mut().unwrap().remove("gait");
        t
    };
    assert_eq!(trials("alone"), trials("sweep"));
    // Another root seed learns another walker.
    let run = gaitlab()
        .args([
            "walk",
            "learn",
            "--robust-trials",
            "1",
            "--action-time",
            "0.25",
            "--seed",
            "1",
        ])
        .arg("--poses")
        .arg(&lib)
        .args(["--preset", &common::smoke_preset(), "--out", "seed1"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_ran(&run);
    assert!(file("seed1", net) != file("sweep", net));
}
