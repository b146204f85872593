//! `gaitlab reproduce` end to end on a tiny budget: every part runs and the report
//! holds the paper's three tables.

use std::path::Path;

mod common;
use common::{assert_ran, gaitlab};

#[test]
fn reproduce_smoke_run_writes_the_report_with_tables_2_3_4() {
    let out = std::env::temp_dir().join(format!("gaitlab-test-{}-reproduce", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let preset = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/smoke.toml");
    let run = gaitlab()
        .args([
            "reproduce",
            "--robust-trials",
            "2",
            "--baseline-trials",
            "1",
            "--preset",
        ])
        .arg(&preset)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&run);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for heading in ["Fall module", "Table 2", "Table 3", "Table 4"] {
        assert!(report.contains(heading), "{heading} missing in\n{report}");
    }
    assert!(!report.contains("missing:"), "{report}");
    // Learning curves of both levels, shown in the report.
    for curves in ["poses/learning_curves.svg", "walk/learning_curves.svg"] {
        let svg = std::fs::read_to_string(out.join(curves)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("polyline"),
            "{curves}"
        );
        assert!(
            report.contains(&format!("({curves})")),
            "{curves} not shown"
        );
    }
    // A 3D replay of each walker and each baseline mode, linked from the report.
    for page in [
        "walk/at-0.15/replay.html",
        "walk/at-0.25/replay.html",
        "baseline/replay-normal.html",
        "baseline/replay-fast.html",
    ] {
        assert!(out.join(page).is_file(), "{page} missing");
        assert!(report.contains(&format!("({page})")), "{page} not linked");
    }
    let walk: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("walk/summary.json")).unwrap())
            .unwrap();
    let walkers = walk["walkers"].as_array().unwrap();
    assert_eq!(walkers.len(), 2);
    // Table 3 says what the sonars' distance was measured from.
    assert_eq!(walk["distance_from"], "chest", "{walk}");
    assert!(
        report.contains("time to 8 cm (sonars from the chest)"),
        "{report}"
    );
    for w in walkers {
        for key in [
            "poses_used",
            "time_to_goal_s",
            "speed_cm_s",
            "iterations_to_converge",
            "falls",
            "trials",
        ] {
            assert!(w.get(key).is_some(), "{key} missing in {w}");
        }
    }
    // Every walker can be run by `gaitlab eval` later.
    let eval = gaitlab()
        .args([
            "eval",
            &format!("walker:{}", out.join("walk/at-0.15").display()),
            "--trials",
            "2",
            "--seconds",
            "1",
            "--json",
        ])
        .output()
        .unwrap();
    assert_ran(&eval);
    let eval: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    assert_eq!(eval["summary"]["trials"], 2, "{eval}");
    // `gaitlab report` regenerates the same report from the files alone.
    let again = gaitlab().arg("report").arg(&out).output().unwrap();
    assert!(again.status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        report
    );
}
