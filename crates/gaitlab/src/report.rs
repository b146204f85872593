//! The reproduction report: the paper's Tables 2, 3 and 4 regenerated from the
//! summary files of a `gaitlab reproduce` run directory, as Markdown.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use gait_tasks::DistanceFrom;
use serde_json::Value;

/// The paper's Table 2 (angles of pose 1, degrees): (left joint, value, right joint, value).
pub const TABLE_2: [(&str, f64, &str, f64); 12] = [
    ("HeadPitch", 0.0, "HeadYaw", 0.0),
    ("LShoulderPitch", 105.20, "RShoulderPitch", 105.08),
    ("LShoulderRoll", 15.69, "RShoulderRoll", -15.31),
    ("LElbowYaw", -85.87, "RElbowYaw", 85.85),
    ("LElbowRoll", -29.59, "RElbowRoll", 29.72),
    ("LWristYaw", 0.00, "RWristYaw", 0.00),
    ("LHipYawPitch", 0.00, "RHipYawPitch", 0.00),
    ("LHipRoll", 2.87, "RHipRoll", 2.87),
    ("LHipPitch", -18.51, "RHipPitch", -18.51),
    ("LKneePitch", 48.04, "RKneePitch", 48.04),
    ("LAnklePitch", -29.53, "RAnklePitch", -29.53),
    ("LAnkleRoll", -6.33, "RAnkleRoll", -6.33),
];

/// Words for what a walk run measured its distance from, as its tables say it.
pub fn measured_from(from: DistanceFrom) -> &'static str {
    match from {
        DistanceFrom::Chest => "from the chest",
        DistanceFrom::Feet => "from the feet",
    }
}

/// The paper's Table 3: (action time s, poses, time s, speed cm/s).
pub const TABLE_3: [(f64, &str, f64, f64); 4] = [
    (0.10, "10, 1, 3, 4, 7, 7, 8, 12", 1.621, 4.93),
    (0.15, "1, 3, 4, 7, 12", 1.520, 5.26),
    (0.20, "1, 3, 4, 7, 12", 2.200, 3.63),
    (0.25, "1, 4, 7, 12", 2.015, 3.97),
];

fn read(path: &Path) -> Result<Value> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("invalid JSON in {}", path.display()))
}

fn num(v: &Value, digits: usize) -> String {
    v.as_f64()
        .map_or("-".to_owned(), |x| format!("{x:.digits$}"))
}

/// A number with its unit, or "-" alone when there is none.
fn with_unit(v: &Value, digits: usize, unit: &str) -> String {
    v.as_f64()
        .map_or("-".to_owned(), |x| format!("{x:.digits$} {unit}"))
}

/// Writes the Markdown report of the run directory `dir` (with `fall/`, `poses/`,
/// `walk/`, `baseline/` inside; missing parts are reported as missing).
pub fn render(dir: &Path) -> Result<String> {
    let mut md = String::new();
    writeln!(md, "# gaitlab: the paper's tables, regenerated\n")?;
    writeln!(
        md,
        "Run directory: `{}`. Every number below was measured in this run; the paper's values are in brackets.\n",
        dir.display()
    )?;

    writeln!(md, "## Fall module (section 4.2.2)\n")?;
    match read(&dir.join("fall/report.json")) {
        Ok(r) => {
            writeln!(
                md,
                "| samples | held-out accuracy | precision | recall | warning before ground truth | inference |"
            )?;
            writeln!(md, "|---|---|---|---|---|---|")?;
            writeln!(
                md,
                "| {} (paper: 790) | {} % | {} % | {} % | {} s on average | {} us (paper: < 0.2 s; NAOqi 3 s) |\n",
                r["samples"],
                num(&(r["accuracy"].as_f64().unwrap_or(0.0) * 100.0).into(), 2),
                num(&(r["precision"].as_f64().unwrap_or(0.0) * 100.0).into(), 2),
                num(&(r["recall"].as_f64().unwrap_or(0.0) * 100.0).into(), 2),
                num(&r["mean_lead_s"], 3),
                num(&r["inference_us"], 2)
            )?;
        }
        Err(e) => writeln!(md, "missing: {e:#}\n")?,
    }

    writeln!(md, "## Level 1: the 12 poses (section 4.3)\n")?;
    match read(&dir.join("poses/summary.json")) {
        Ok(s) => {
            writeln!(
                md,
                "| pose | found | iterations | ZMP reached (cm) |\n|---|---|---|---|"
            )?;
            let poses = s["poses"].as_array().cloned().unwrap_or_default();
            for p in &poses {
                let zmp = p["zmp_cm"].as_array().map_or("no contact".to_owned(), |z| {
                    format!("x {}, y {}", num(&z[0], 2), num(&z[1], 2))
                });
                writeln!(
                    md,
                    "| {} | {} | {} | {zmp} |",
                    p["id"],
                    if p["found"] == true { "yes" } else { "no" },
                    p["iterations"]
                )?;
            }
            writeln!(
                md,
                "\n{} environment steps in {} s of pose runs (summed over the runs, which share the cores).\n",
                s["env_steps"],
                num(&s["pose_run_seconds"], 1)
            )?;
            if let Some(p1) = poses.iter().find(|p| p["id"] == 1) {
                writeln!(
                    md,
                    "### Table 2: angles of pose 1 (degrees), ours [paper]\n"
                )?;
                writeln!(
                    md,
                    "| joint | ours [paper] | joint | ours [paper] |\n|---|---|---|---|"
                )?;
                for (l, lp, r, rp) in TABLE_2 {
                    let v = |n: &str| num(&p1["joint_deg"][n], 2);
                    writeln!(
                        md,
                        "| {l} | {} [{lp:.2}] | {r} | {} [{rp:.2}] |",
                        v(l),
                        v(r)
                    )?;
                }
                writeln!(md)?;
            }
        }
        Err(e) => writeln!(md, "missing: {e:#}\n")?,
    }

    writeln!(md, "## Level 2: Table 3, learning to walk (section 4.4)\n")?;
    match read(&dir.join("walk/summary.json")) {
        Ok(s) => {
            let from = serde_json::from_value::<DistanceFrom>(s["distance_from"].clone())
                .map_or(String::new(), |f| format!(" {}", measured_from(f)));
            writeln!(
                md,
                "| action time | number of poses | list of poses | time to 8 cm (sonars{from}) | speed | body moved by then (ground truth) | iterations to converge | 10 trials of 5 s: reached 8 cm | falls | robust trials: falls |"
            )?;
            writeln!(md, "|---|---|---|---|---|---|---|---|---|---|")?;
            for w in s["walkers"].as_array().cloned().unwrap_or_default() {
                let at = w["action_time_s"].as_f64().unwrap_or(0.0);
                let paper = TABLE_3.iter().find(|r| (r.0 - at).abs() < 1e-9);
                let list: Vec<String> = w["poses_used"]
                    .as_array()
                    .map_or(vec![], |a| a.iter().map(|v| v.to_string()).collect());
                let (pl, pt, ps) = paper.map_or(("-".into(), "-".into(), "-".into()), |r| {
                    (r.1.to_owned(), format!("{:.3}", r.2), format!("{:.2}", r.3))
                });
                writeln!(
                    md,
                    "| {at:.2} s | {} [{}] | {} [{pl}] | {} [{pt} s] | {} [{ps} cm/s] | {} | {} [2500-2800] | {} | {}/{} [0/10] | {}/{} |",
                    list.len(),
                    pl.split(',').count(),
                    if list.is_empty() {
                        "not reached".to_owned()
                    } else {
                        list.join(", ")
                    },
                    with_unit(&w["time_to_goal_s"], 3, "s"),
                    with_unit(&w["speed_cm_s"], 2, "cm/s"),
                    w["truth_distance_m"]
                        .as_f64()
                        .map_or("-".to_owned(), |d| format!("{:.1} cm", 100.0 * d)),
                    w["iterations_to_converge"]
                        .as_u64()
                        .map_or("-".to_owned(), |n| n.to_string()),
                    w["trials_reached"]
                        .as_u64()
                        .map_or("-".to_owned(), |n| format!("{n}/{}", w["trials"])),
                    w["falls"],
                    w["trials"],
                    w["robust_falls"],
                    w["robust_trials"],
                )?;
            }
            writeln!(
                md,
                "\nThe time to 8 cm is the fastest greedy episode of training, by the sonars{from} (the paper reads them from the chest); the body's move by then (the torso's, ground truth) and the 10 trials of 5 s (the centre of mass's, ground truth) are not, so a lean toward the wall shows as a short move and no trial reaching 8 cm.\n\n{} environment steps in {} s of walker runs (summed over the runs, which share the cores).\n",
                s["env_steps"],
                num(&s["walker_run_seconds"], 1)
            )?;
        }
        Err(e) => writeln!(md, "missing: {e:#}\n")?,
    }

    writeln!(
        md,
        "## Table 4: the ZMP walking engine (stand-in for NAO's built-in walk)\n"
    )?;
    match read(&dir.join("baseline/summary.json")) {
        Ok(s) => {
            writeln!(
                md,
                "| mode | distance | time to 8 cm | speed | falls in trials of 5 s | paper |\n|---|---|---|---|---|---|"
            )?;
            for m in s.as_array().cloned().unwrap_or_default() {
                let paper = if m["mode"] == "fast" {
                    "8 cm in 1.30 s, 6.153 cm/s, 3/10 falls"
                } else {
                    "8 cm in 2.04 s, 3.92 cm/s"
                };
                writeln!(
                    md,
                    "| {} | 8 cm | {} s | {} cm/s | {}/{} | {paper} |",
                    m["mode"].as_str().unwrap_or("?"),
                    num(&m["time_to_8cm_s"], 3),
                    num(&m["speed_cm_s"], 2),
                    m["falls"],
                    m["trials"]
                )?;
            }
            writeln!(md)?;
        }
        Err(e) => writeln!(md, "missing: {e:#}\n")?,
    }

    let curves: Vec<&str> = ["poses", "walk"]
        .into_iter()
        .filter(|sub| dir.join(sub).join(crate::curves::FILE).is_file())
        .collect();
    if !curves.is_empty() {
        writeln!(md, "## Learning curves\n")?;
        for sub in curves {
            let file = format!("{sub}/{}", crate::curves::FILE);
            writeln!(md, "![{sub}]({file})\n")?;
        }
    }

    let mut pages: Vec<String> = ["walk", "baseline"]
        .iter()
        .filter_map(|sub| std::fs::read_dir(dir.join(sub)).ok())
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .flat_map(|p| {
            if p.is_dir() {
                vec![p.join("replay.html")]
            } else {
                vec![p]
            }
        })
        .filter(|p| p.extension().is_some_and(|e| e == "html") && p.is_file())
        .filter_map(|p| p.strip_prefix(dir).ok().map(|r| r.display().to_string()))
        .collect();
    pages.sort();
    if !pages.is_empty() {
        writeln!(
            md,
            "## 3D replays\n\nTrial 0 of each walker and each baseline mode (`gaitlab view`); open them in a browser:\n"
        )?;
        for page in &pages {
            writeln!(md, "- [{page}]({page})")?;
        }
        writeln!(md)?;
    }
    Ok(md)
}
