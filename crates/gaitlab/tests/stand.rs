//! `gaitlab stand` end to end: its JSON, and its errors on bad input.

use crate::common;
use common::{assert_ran, gaitlab};

#[test]
fn stand_json_has_the_documented_fields() {
    let out = gaitlab()
        .args(["stand", "--seconds", "1", "--json"])
        .output()
        .unwrap();
    assert_ran(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "mass_kg",
        "fsr_total_n",
        "fsr_n",
        "zmp_left_cm",
        "zmp_right_cm",
        "torso_angle_deg",
        "sonar_m",
        "wall_distance_m",
        "fell",
        "sim_seconds",
        "wall_seconds",
        "realtime_factor",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    assert_eq!(v["fsr_n"].as_array().unwrap().len(), 8);
    assert_eq!(v["fell"], false);
    let weight = v["mass_kg"].as_f64().unwrap() * 9.81;
    assert!((v["fsr_total_n"].as_f64().unwrap() - weight).abs() < 0.02 * weight);
    assert!((v["sim_seconds"].as_f64().unwrap() - 1.0).abs() < 1e-9);
}

#[test]
fn stand_prints_a_table_by_default() {
    let out = gaitlab()
        .args(["stand", "--seconds", "0.2"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("FSR total") && text.contains("ZMP left") && text.contains("sonar"),
        "{text}"
    );
}

#[test]
fn a_missing_robot_file_is_a_clear_error_and_a_failure_exit() {
    let out = gaitlab()
        .args(["stand", "--robot", "/nonexistent/nao.toml"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nonexistent/nao.toml"), "{err}");
}

#[test]
fn impossible_durations_are_refused() {
    for s in ["-1", "0", "nan"] {
        let out = gaitlab()
            .args(["stand", &format!("--seconds={s}")])
            .output()
            .unwrap();
        assert!(!out.status.success(), "--seconds {s} was accepted");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--seconds"));
    }
    let out = gaitlab()
        .args(["stand", "--wall-distance", "0.01"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("wall_distance_m"));
}

#[test]
fn output_into_a_closed_pipe_ends_quietly() {
    // `gaitlab stand | head -0`: the reader is gone before the first line is written.
    for args in [
        &["stand", "--seconds", "0.2"][..],
        &["stand", "--seconds", "0.2", "--json"],
    ] {
        let mut child = gaitlab()
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {:?} {err}", out.status);
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{err}"
        );
    }
}
