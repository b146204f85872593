//! Robots from their files alone: the 12-joint test biped of `tests/data/biped12`
//! (its own joint names, no arms, no coupled joints, a vertical hip yaw) stands,
//! learns a smoke pose and a smoke walk, and is refused by the walking engine, whose
//! walks need the robot file's `[walk]` section, with a clear message; every robot of
//! `robots/` runs a smoke level 1 and the walking engine's walk.

use std::path::{Path, PathBuf};

use crate::common;
use common::{assert_ran, empty_dir, gaitlab, smoke_preset};

fn biped12() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/biped12/biped12.toml")
}

fn json(out: &std::process::Output) -> serde_json::Value {
    assert_ran(out);
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_test_biped_stands_on_its_force_sensors() {
    let v = json(
        &gaitlab()
            .arg("--robot")
            .arg(biped12())
            .args(["stand", "--seconds", "10", "--json"])
            .output()
            .unwrap(),
    );
    let m_g = v["mass_kg"].as_f64().unwrap() * 9.81;
    let fsr = v["fsr_total_n"].as_f64().unwrap();
    assert!((fsr - m_g).abs() < 0.02 * m_g, "FSRs {fsr} N, m g {m_g} N");
    assert_eq!(v["fell"], false);
    // Its own joints, by its own names.
    let joints = v["joint_deg"].as_object().unwrap();
    assert_eq!(joints.len(), 12);
    assert!(
        (joints["l_knee"].as_f64().unwrap() - 40.0).abs() < 2.0,
        "{v}"
    );
    assert!(!joints.contains_key("LKneePitch"));
    // The two feet's ZMPs mirror each other.
    let (l, r) = (&v["zmp_left_cm"], &v["zmp_right_cm"]);
    let x = |z: &serde_json::Value, k: usize| z[k].as_f64().unwrap();
    assert!(
        (x(l, 0) + x(r, 0)).abs() < 0.05 && (x(l, 1) - x(r, 1)).abs() < 0.05,
        "{l} {r}"
    );
}

#[test]
fn the_test_biped_runs_a_smoke_level_1_and_level_2() {
    let dir = empty_dir("biped12");
    let poses = json(
        &gaitlab()
            .arg("--robot")
            .arg(biped12())
            .args([
                "poses",
                "learn",
                "--pose",
                "1",
                "--json",
                "--preset",
                &smoke_preset(),
                "--out",
            ])
            .arg(dir.join("poses"))
            .output()
            .unwrap(),
    );
    assert_eq!(poses["env_steps"], 120, "{poses}");
    let pose = &poses["poses"][0];
    assert_eq!(pose["joint_deg"].as_object().unwrap().len(), 12, "{pose}");
    let library = dir.join("poses/poses.toml");
    let walk = json(
        &gaitlab()
            .arg("--robot")
            .arg(biped12())
            .args([
                "walk",
                "learn",
                "--action-time",
                "0.15",
                "--robust-trials",
                "1",
                "--json",
            ])
            .args(["--preset", &smoke_preset(), "--poses"])
            .arg(&library)
            .arg("--out")
            .arg(dir.join("walk"))
            .output()
            .unwrap(),
    );
    assert_eq!(walk["env_steps"], 60, "{walk}");
    assert_eq!(walk["walkers"][0]["trials"], 10, "{walk}");
    // The walker runs under eval too, before the wall it was trained with.
    let eval = json(
        &gaitlab()
            .arg("--robot")
            .arg(biped12())
            .arg("eval")
            .arg(format!("walker:{}", dir.join("walk/at-0.15").display()))
            .args(["--trials", "1", "--seconds", "1", "--json"])
            .output()
            .unwrap(),
    );
    assert_eq!(eval["summary"]["trials"], 1, "{eval}");
}

#[test]
fn the_walking_engine_refuses_a_robot_without_a_walking_body() {
    let dir = empty_dir("biped12-baseline");
    let out = gaitlab()
        .arg("--robot")
        .arg(biped12())
        .args(["baseline", "--trials", "1"])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("[walk]") && err.contains("biped12.toml"),
        "{err}"
    );
}

/// Every robot of the data folder (`robots/NAME/NAME.toml`), as `gaitlab info` lists them.
fn shipped_robots() -> Vec<PathBuf> {
    let (robots, _) = gait_runs::data::shipped();
    assert!(robots.len() >= 2, "{robots:?}");
    robots.iter().map(gait_runs::data::resolve_robot).collect()
}

#[test]
fn every_shipped_robot_learns_a_smoke_pose_and_walks_with_the_engine() {
    for robot in shipped_robots() {
        let name = robot.file_stem().unwrap().to_string_lossy().into_owned();
        let dir = empty_dir(&format!("every-robot-{name}"));
        let poses = json(
            &gaitlab()
                .arg("--robot")
                .arg(&robot)
                .args(["poses", "learn", "--pose", "1", "--json"])
                .args(["--preset", &smoke_preset(), "--out"])
                .arg(dir.join("poses"))
                .output()
                .unwrap(),
        );
        // The smoke budget, or less when the pose is found before it ends.
        let steps = poses["env_steps"].as_u64().unwrap();
        assert!((1..=120).contains(&steps), "{name}: {poses}");
        assert_eq!(poses["poses"][0]["id"], 1, "{name}: {poses}");
        let joints = poses["poses"][0]["joint_deg"].as_object().unwrap().len();
        assert_eq!(joints, robot_joints(&robot), "{name}");
        // The engine's normal walk: 1 m in 15 s, upright.
        let eval = json(
            &gaitlab()
                .arg("--robot")
                .arg(&robot)
                .args([
                    "eval",
                    "baseline:normal",
                    "--trials",
                    "1",
                    "--seconds",
                    "15",
                ])
                .args(["--goal", "1.0", "--wall-distance", "3", "--json"])
                .output()
                .unwrap(),
        );
        let s = &eval["summary"];
        assert_eq!(s["falls"], 0, "{name}: {s}");
        assert_eq!(s["reached_goal"], 1, "{name}: {s}");
    }
}

fn robot_joints(toml: &Path) -> usize {
    gait_runs::load_robot(toml).unwrap().joints.len()
}
