//! `gaitlab view`: the 3D replay page of a trial.

use crate::common;
use common::{assert_ran, empty_dir, gaitlab, replay_of};

#[test]
fn view_writes_a_page_with_the_trial_frame_by_frame() {
    let dir = empty_dir("view");
    let out = dir.join("walk.html");
    let run = gaitlab()
        .args(["view", "baseline:normal", "--seconds", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&run);
    assert!(String::from_utf8_lossy(&run.stdout).contains("51 frames"));
    let replay = replay_of(&std::fs::read_to_string(&out).unwrap());
    let frames = replay["frames"].as_array().unwrap();
    // One frame at the start and one every 20 ms of the second.
    assert_eq!(frames.len(), 51);
    assert_eq!(frames[50]["t"].as_f64(), Some(1.0));
    // The robot is its own geoms (12 in the NAO's model), each posed in every frame.
    let shapes = replay["shapes"].as_array().unwrap();
    assert_eq!(shapes.len(), 12, "{shapes:?}");
    let kinds: Vec<&str> = shapes.iter().map(|s| s["kind"].as_str().unwrap()).collect();
    for kind in ["box", "sphere", "capsule"] {
        assert!(kinds.contains(&kind), "{kinds:?}");
    }
    for f in frames {
        assert_eq!(f["geoms"].as_array().unwrap().len(), 7 * shapes.len());
    }
    // The robot walked: its centre of mass and its torso geom moved forward (mm).
    let com_x = |f: &serde_json::Value| f["body"][0].as_f64().unwrap();
    assert!(com_x(&frames[50]) > com_x(&frames[0]) + 10.0);
    let torso = kinds.iter().position(|k| *k == "box").unwrap();
    let geom_x = |f: &serde_json::Value| f["geoms"][7 * torso].as_f64().unwrap();
    assert!(geom_x(&frames[50]) > geom_x(&frames[0]) + 10.0);
    // Standing at the start, each foot's four force sensors carry about half of m g
    // (tenths of a newton) and each foot has a ZMP.
    let first = &frames[0];
    for foot in 0..2 {
        let sum: f64 = (0..4)
            .map(|j| first["fsr"][foot][j].as_f64().unwrap())
            .sum();
        let load = first["load_n"][foot].as_f64().unwrap();
        assert!(
            (sum / 10.0 - load).abs() < 0.5,
            "foot {foot}: {sum} against {load} N"
        );
        assert!(first["zmp"][foot].is_array(), "foot {foot} has a ZMP");
    }
    assert!(replay.get("target").is_none(), "a walk has no pose target");
    assert!(replay["wall_x_mm"].as_i64().unwrap() > 700);
}

#[test]
fn view_refuses_a_page_that_is_not_html_and_writes_nothing() {
    let dir = empty_dir("view-bad");
    let out = dir.join("walk.txt");
    let run = gaitlab()
        .args(["view", "baseline:normal", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("walk.txt"));
    assert!(!out.exists());
}
