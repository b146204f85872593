//! `gaitlab view`: the 3D replay page of a trial.

mod common;
use common::{assert_ran, empty_dir, gaitlab};

/// The replay data a page carries.
fn replay_of(page: &str) -> serde_json::Value {
    let open = r#"<script id="replay" type="application/json">"#;
    let start = page.find(open).expect("the data element") + open.len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end]).unwrap()
}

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
    let segments = |f: &serde_json::Value| f["segments"].as_array().unwrap().clone();
    assert!(segments(&frames[0]).len() > 20, "a whole skeleton");
    assert_eq!(segments(&frames[0]).len(), segments(&frames[50]).len());
    // The robot walked: the mean x of its segment ends moved forward.
    let mean_x = |f: &serde_json::Value| {
        let s = segments(f);
        let xs: Vec<f64> = s
            .iter()
            .flat_map(|seg| seg.as_array().unwrap().clone())
            .map(|p| p[0].as_f64().unwrap())
            .collect();
        xs.iter().sum::<f64>() / xs.len() as f64
    };
    assert!(
        mean_x(&frames[50]) > mean_x(&frames[0]) + 10.0,
        "moved forward (mm)"
    );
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
