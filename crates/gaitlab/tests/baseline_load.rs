//! `gaitlab baseline --joint-load` end to end, and the closed-loop modes by name.

use crate::common;
use common::{assert_ran, gaitlab};

#[test]
fn joint_load_reports_every_leg_motor_against_its_ratings() {
    let o = gaitlab()
        .args(["baseline", "--joint-load", "fast", "--joint-load", "quick"])
        .args(["--window", "1,2", "--json"])
        .output()
        .unwrap();
    assert_ran(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let reports = v.as_array().unwrap();
    assert_eq!(reports.len(), 2);
    assert_eq!(reports[1]["gait"], "baseline:quick");
    for r in reports {
        let joints = r["joints"].as_array().unwrap();
        assert_eq!(joints.len(), 11, "{r}");
        for j in joints {
            let torque = j["torque_nm"].as_f64().unwrap();
            assert!(torque > 0.0 && torque <= j["torque_rating_nm"].as_f64().unwrap());
            assert!(j["speed_rating_rad_s"].as_f64().unwrap() > 4.0, "{j}");
        }
    }
    let bad = gaitlab()
        .args(["baseline", "--joint-load", "slow"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    let bad = gaitlab()
        .args(["baseline", "--joint-load", "fast", "--window", "3,1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && err.contains("--window"), "{err}");
}

#[test]
fn eval_names_every_baseline_mode() {
    let o = gaitlab()
        .args(["eval", "baseline:slow", "--trials", "1", "--seconds", "0.5"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("normal, fast, steady, quick, brisk, side, turn"),
        "{err}"
    );
}
