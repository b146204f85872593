//! `gaitlab reproduce` end to end on a tiny budget: every part runs and the report
//! holds the paper's three tables.

use std::path::Path;

use serde_json::{Value, json};

use crate::common;
use common::{absent_dir, assert_ran, empty_dir, gaitlab};

#[test]
fn reproduce_smoke_run_writes_the_report_with_tables_2_3_4() {
    let out = absent_dir("reproduce");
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
    // The cost of one network update, timed in both levels' training loops.
    let cost = report
        .split("| level 1 (poses) | ")
        .nth(1)
        .expect("the update cost of level 1");
    let us: f64 = cost.split(" µs").next().unwrap().parse().unwrap();
    assert!(us > 0.0 && us < 1e6, "{us} µs an update");
    assert!(report.contains("| level 2 (walk) | "), "{report}");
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
    // The same report as one page, the learning curves inline, with the figures of
    // the soles' regions and of Tables 3 and 4, and the replays linked.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for part in [
        "<h2>Fall module (section 4.2.2)</h2>",
        "<h2>Figures</h2>",
        "the paper's figures 5-6",
        "Table 3 as bars",
        "Table 4 as bars",
        "Every pose (the paper's figure 16)",
        "<b>Pose 1</b>",
        "strips of poses (the paper's figure 17)",
        "<b>Walker at 0.15 s</b>",
        "A walk's ZMP trace",
        "url(data:image/png;base64,",
        "<td>",
        "href=\"walk/at-0.15/replay.html\"",
    ] {
        assert!(html.contains(part), "{part} missing in report.html");
    }
    assert!(!html.contains("<img"), "every figure is inline: {html}");
    // Each walker's strip shows its cycle or its kept greedy episode in order.
    let strips = html.matches("<p><b>Walker at").count();
    assert_eq!(strips, 2, "a strip a walker");
    assert_eq!(
        html.matches("its cycle:").count() + html.matches("of its kept greedy episode").count(),
        strips
    );
    assert!(
        html.matches("<svg").count() >= 5,
        "two curves and three figures"
    );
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
    // The paper's level 2 with one element added at a time: Table 3's ablation rows.
    for (dir, label) in [
        ("ablation-upright-hold", "0.10 s + upright hold"),
        ("ablation-from-feet", "0.10 s + distance from the feet"),
        ("ablation-both", "0.10 s + both"),
    ] {
        assert!(out.join(dir).join("summary.json").is_file(), "{dir}");
        assert!(
            report.contains(&format!("| {label} |")),
            "{label} in\n{report}"
        );
    }
    let feet: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("ablation-from-feet/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(feet["distance_from"], "feet");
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
    assert_pinned(&out);
    // A walker's cycle: extracted, written, and run open-loop as a gait of its own.
    let walker = out.join("walk/at-0.15");
    let cycle = gaitlab()
        .args(["walk", "cycle", "--seconds", "6", "--json"])
        .arg(&walker)
        .output()
        .unwrap();
    assert_ran(&cycle);
    let cycle: Value = serde_json::from_slice(&cycle.stdout).unwrap();
    let period = cycle["period_s"].as_f64().unwrap();
    let poses = cycle["poses"].as_array().unwrap().len();
    assert!(
        poses >= 1 && (period - 0.15 * poses as f64).abs() < 1e-9,
        "{cycle}"
    );
    let file = walker.join("cycle.json");
    assert!(file.is_file());
    let open_loop = gaitlab()
        .arg("eval")
        .arg(format!("cycle:{}", file.display()))
        .args(["--trials", "1", "--seconds", "1", "--json"])
        .output()
        .unwrap();
    assert_ran(&open_loop);
    let open_loop: Value = serde_json::from_slice(&open_loop.stdout).unwrap();
    assert_eq!(open_loop["summary"]["trials"], 1, "{open_loop}");
    // `gaitlab report` regenerates the same report from the files alone.
    let again = gaitlab().arg("report").arg(&out).output().unwrap();
    assert!(again.status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        report
    );
}

#[test]
fn report_refuses_a_directory_another_process_holds_and_one_that_is_no_run() {
    let entries = |dir: &Path| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    let report = |dir: &Path| gaitlab().arg("report").arg(dir).output().unwrap();
    let refused = |dir: &Path, says: &str| {
        let run = report(dir);
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            run.status.code() == Some(1) && err.contains(says),
            "{}: {err}",
            dir.display()
        );
    };
    // An empty directory and a foreign one: no run, left as they were.
    let empty = empty_dir("report-empty");
    refused(&empty, "is not a `gaitlab reproduce` run directory");
    assert!(entries(&empty).is_empty());
    let foreign = empty_dir("report-foreign");
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    refused(&foreign, "holds none of fall/report.json");
    assert_eq!(entries(&foreign), ["notes.txt"]);

    // A run another process holds is refused, and its report left unwritten.
    let run = empty_dir("report-locked");
    std::fs::create_dir(run.join("fall")).unwrap();
    std::fs::write(run.join("fall/report.json"), "{}").unwrap();
    let lock = gait_runs::rundir::lock_run_dir(&run).unwrap();
    refused(
        &run,
        &format!(
            "in use by another gaitlab process (pid {})",
            std::process::id()
        ),
    );
    assert_eq!(entries(&run), [".gaitlab.lock", "fall"]);
    // Once it is free, the report is written (the unreadable section as missing).
    drop(lock);
    assert_ran(&report(&run));
    assert!(run.join("report.md").is_file() && run.join("report.html").is_file());
}

/// The smoke reproduction's results, pinned: what each level learned and what its
/// trials measured, without wall times or paths. A change of behaviour (not of
/// speed) fails here; `tests/data/smoke_pinned.json` is rewritten when
/// `GAITLAB_WRITE_PIN=1` is set, for a change that means to alter results.
fn assert_pinned(out: &Path) {
    let read = |file: &str| -> Value {
        let path = out.join(file);
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    };
    let fall = read("fall/report.json");
    let poses = read("poses/summary.json");
    let walk = read("walk/summary.json");
    let baseline = read("baseline/summary.json");
    let rows = |file: &str| -> Value {
        read(file)["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                json!([
                    r["distance_m"],
                    r["max_yaw_deg"],
                    r["fell"],
                    r["time_to_goal_s"]
                ])
            })
            .collect()
    };
    let walkers: Vec<Value> = walk["walkers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| {
            let dir = format!("walk/at-{:.2}", w["action_time_s"].as_f64().unwrap());
            json!({
                "action_time_s": w["action_time_s"],
                "poses_used": w["poses_used"],
                "time_to_goal_s": w["time_to_goal_s"],
                "iterations_to_converge": w["iterations_to_converge"],
                "trials": rows(&format!("{dir}/trials.json")),
                "robust_trials": rows(&format!("{dir}/trials_robust.json")),
            })
        })
        .collect();
    let digest = json!({
        "fall": [fall["samples"], fall["accuracy"], fall["precision"], fall["recall"]],
        "poses": poses["poses"].as_array().unwrap().iter().map(|p| json!({
            "id": p["id"], "found": p["found"], "iterations": p["iterations"],
            "zmp_cm": p["zmp_cm"], "joint_deg": p["joint_deg"],
        })).collect::<Vec<_>>(),
        "env_steps": [poses["env_steps"], walk["env_steps"]],
        "walkers": walkers,
        "baseline": baseline.as_array().unwrap().iter().map(|m| json!([
            m["mode"], m["time_to_goal_s"], m["sustained_speed_cm_s"], m["falls"],
        ])).collect::<Vec<_>>(),
        "baseline_trials": read("baseline/trials.json").as_array().unwrap().iter().map(|r| {
            r["rows"].as_array().unwrap().iter().map(|t| json!([t["distance_m"], t["max_yaw_deg"]])).collect::<Vec<_>>()
        }).collect::<Vec<_>>(),
    });
    // The replay pages' data, byte for byte but for the run directory's path in it
    // (the viewer around it is the bundle's, checked in a browser by `scripts/web.sh`).
    let replays: Vec<Value> = [
        "walk/at-0.15/replay.html",
        "walk/at-0.25/replay.html",
        "baseline/replay-normal.html",
        "baseline/replay-fast.html",
    ]
    .iter()
    .map(|page| {
        let page_text = std::fs::read_to_string(out.join(page)).unwrap();
        let text = common::replay_text(&page_text).replace(&out.display().to_string(), "OUT");
        json!([page, text.len(), format!("{:016x}", fnv1a(text.as_bytes()))])
    })
    .collect();
    let mut digest = digest;
    digest["replays"] = Value::Array(replays);
    let pinned = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/smoke_pinned.json");
    if std::env::var_os("GAITLAB_WRITE_PIN").is_some() {
        std::fs::write(
            &pinned,
            serde_json::to_string_pretty(&digest).unwrap() + "\n",
        )
        .unwrap();
    }
    let expected: Value = serde_json::from_str(&std::fs::read_to_string(&pinned).unwrap()).unwrap();
    assert_eq!(
        digest,
        expected,
        "the smoke reproduction's results changed (see {}); got\n{}",
        pinned.display(),
        serde_json::to_string_pretty(&digest).unwrap()
    );
}

/// The 64-bit FNV-1a hash of `bytes` (a fingerprint, not a security measure).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn a_gait_style_reproduction_learns_stepping_poses_and_walks_a_course() {
    let out = absent_dir("reproduce-gait");
    let preset = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/smoke_gait.toml");
    let reproduce = || {
        gaitlab()
            .args([
                "reproduce",
                "--robust-trials",
                "2",
                "--baseline-trials",
                "1",
            ])
            .args(["--verify-trials", "2", "--preset"])
            .arg(&preset)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    assert_ran(&reproduce());
    let read = |file: &str| -> Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(file)).unwrap()).unwrap()
    };
    // Level 1: a paper pose and a stepping pose, the stepping one with its goal on the
    // swing foot in the library, and both under the randomised verify.
    let library = std::fs::read_to_string(out.join("poses/poses.toml")).unwrap();
    assert!(
        library.contains("id = 13") && library.contains("[pose.step]"),
        "{library}"
    );
    let verify = read("poses/robust_verify.json");
    let rows = verify["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert!(rows.iter().all(|r| r["trials"] == 2), "{verify}");
    // Each trial that stood left its ZMP for the report's spread, one a trial at most.
    for r in rows {
        let zmps = r["zmp_cm"].as_array().map_or(0, Vec::len) as u64;
        let stood = r["trials"].as_u64().unwrap() - r["falls"].as_u64().unwrap();
        assert!(zmps <= stood, "{r}");
    }
    assert!(
        rows.iter()
            .any(|r| r["zmp_cm"].as_array().is_some_and(|z| !z.is_empty())),
        "{verify}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Small dots: the ZMP of each randomised verify trial"));
    // Level 2: a course by odometry, its trials by ground truth, and the walkers' cycles.
    let walk = read("walk/summary.json");
    assert_eq!(walk["distance_from"], "odometry");
    assert_eq!(walk["goal_distance_m"], 0.5);
    let cycles = read("walk/cycles.json");
    assert_eq!(cycles.as_array().unwrap().len(), 2, "{cycles}");
    let trials = read("walk/at-0.15/trials.json");
    assert_eq!(trials["config"]["goal_distance_m"], 0.5);
    assert_eq!(trials["config"]["stop_at_goal"], true);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for heading in [
        "The poses under randomised servos and noise",
        "Level 2: a course by odometry",
        "gait cycles, open-loop",
        "Table 4",
        "Robustness: terrains and pushes",
    ] {
        assert!(report.contains(heading), "{heading} missing in\n{report}");
    }
    // The robustness table: both baseline modes and every walker, on the preset's
    // terrains and push.
    let table = read("robustness/robustness.json");
    let gaits: Vec<&str> = (table["gaits"].as_array().unwrap().iter())
        .map(|g| g.as_str().unwrap())
        .collect();
    assert!(
        gaits.starts_with(&["baseline:normal", "baseline:fast"]),
        "{gaits:?}"
    );
    assert!(gaits.iter().any(|g| g.starts_with("walker:")), "{gaits:?}");
    let conditions = table["conditions"].as_array().unwrap().len();
    assert_eq!(conditions, 3, "{table}");
    assert_eq!(
        table["cells"].as_array().unwrap().len(),
        gaits.len() * conditions
    );
    assert!(report.contains("| push 1 N·s |"), "{report}");
    // A course reads no sonar: no ablation rows.
    assert!(!out.join("ablation-from-feet").exists());
    assert!(!report.contains("missing:"), "{report}");
    // Run again: every step, the table included, is read back.
    let again = reproduce();
    assert_ran(&again);
    let text = String::from_utf8_lossy(&again.stdout);
    let line = text
        .lines()
        .find(|l| l.starts_with("robustness:"))
        .unwrap_or_default();
    assert!(line.contains("(read back)"), "{text}");
    let _ = std::fs::remove_dir_all(&out);
}
