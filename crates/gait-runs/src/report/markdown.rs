//! The reproduction report: the paper's Tables 2, 3 and 4 regenerated from the typed
//! summaries of a `gaitlab reproduce` run directory, as Markdown. Each table is
//! rendered here and only here; the paper's values come from [`crate::eval::paper`].

use std::fmt::Write as _;
use std::path::Path;

use gait_tasks::DistanceFrom;
use gait_tasks::activity::Measure;

use crate::eval::baseline::ModeSummary;
use crate::eval::paper::{self, TABLE_2, TABLE_3_ITERATIONS};
use crate::eval::robust_poses::RobustVerify;
use crate::eval::trials::opt;
use crate::gaits::cycle::CycleRow;
use crate::levels::ablation::AblationRun;
use crate::levels::poses::PosesSummary;
use crate::levels::walk_run::WalkSummary;
use crate::runner::error::Result;
use crate::runner::fall::FallReport;
pub use crate::runner::rundir::read_summary;

/// The report file of a reproduction.
pub const REPORT_FILE: &str = "report.md";

/// Where a reproduction keeps its level-3 task.
pub const TASK_RUN_DIR: &str = "goto";

/// The summaries the report's main sections read, one of which every `reproduce`
/// run directory holds once its first step is done (the fall module's report).
pub const SECTION_FILES: [&str; 4] = [
    "fall/report.json",
    "poses/summary.json",
    "walk/summary.json",
    "baseline/summary.json",
];

/// Words for what a walk run measured its distance from, as its tables say it.
pub fn measured_from(from: DistanceFrom) -> &'static str {
    match from {
        DistanceFrom::Chest => "from the chest",
        DistanceFrom::Feet => "from the feet",
        DistanceFrom::Odometry => "by odometry of the feet",
    }
}

/// A number with its unit, or "-" alone when there is none.
fn with_unit(v: Option<f64>, digits: usize, unit: &str) -> String {
    v.map_or("-".to_owned(), |x| format!("{x:.digits$} {unit}"))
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
    match read_summary(&dir.join(SECTION_FILES[0])) {
        Ok(r) => md.push_str(&fall_table(&r)),
        Err(e) => writeln!(md, "missing: {}\n", e.chain())?,
    }
    writeln!(md, "## Level 1: the poses (section 4.3)\n")?;
    match read_summary(&dir.join(SECTION_FILES[1])) {
        Ok(s) => md.push_str(&pose_tables(&s)),
        Err(e) => writeln!(md, "missing: {}\n", e.chain())?,
    }
    let robust = dir
        .join("poses")
        .join(crate::eval::robust_poses::ROBUST_VERIFY_FILE);
    if robust.is_file() {
        writeln!(md, "### The poses under randomised servos and noise\n")?;
        md.push_str(&robust_table(&read_summary(&robust)?));
    }
    let walk: Result<WalkSummary> = read_summary(&dir.join(SECTION_FILES[2]));
    let course = walk
        .as_ref()
        .is_ok_and(|s| s.distance_from == Some(DistanceFrom::Odometry));
    if course {
        writeln!(md, "## Level 2: a course by odometry (beyond the paper)\n")?;
    } else {
        writeln!(md, "## Level 2: Table 3, learning to walk (section 4.4)\n")?;
    }
    let cycles = dir.join("walk").join(crate::gaits::cycle::CYCLES_FILE);
    let cycles: Option<Vec<CycleRow>> = if cycles.is_file() {
        Some(read_summary(&cycles)?)
    } else {
        None
    };
    match walk {
        Ok(s) => md.push_str(&table_3(&s, &crate::levels::ablation::read_ablations(dir))),
        Err(e) => writeln!(md, "missing: {}\n", e.chain())?,
    }
    if let Some(rows) = cycles {
        writeln!(md, "### The walkers' gait cycles, open-loop\n")?;
        md.push_str(&cycle_table(&rows));
    }
    writeln!(
        md,
        "## Table 4: the ZMP walking engine (stand-in for NAO's built-in walk)\n"
    )?;
    match read_summary::<Vec<ModeSummary>>(&dir.join(SECTION_FILES[3])) {
        Ok(modes) => md.push_str(&table_4(&modes)),
        Err(e) => writeln!(md, "missing: {}\n", e.chain())?,
    }
    let robustness = dir
        .join(crate::gaits::robustness::ROBUSTNESS_DIR)
        .join(crate::gaits::robustness::ROBUSTNESS_FILE);
    if robustness.is_file() {
        writeln!(
            md,
            "## Robustness: terrains and pushes (beyond the paper)\n"
        )?;
        md.push_str(&robustness_md(&read_summary(&robustness)?));
    }
    let activities = crate::levels::activity::read_activities(dir)?;
    if !activities.is_empty() {
        writeln!(
            md,
            "## Level 2: activities beyond walking forward (beyond the paper)\n"
        )?;
        md.push_str(&activity_table(&activities));
    }
    let task = dir
        .join(TASK_RUN_DIR)
        .join(crate::runner::rundir::SUMMARY_FILE);
    if task.is_file() {
        writeln!(md, "## Level 3: the task goto (beyond the paper)\n")?;
        md.push_str(&task_table(&read_summary(&task)?));
    }
    let joint_walk = dir
        .join(crate::levels::joint_walk_run::JOINT_WALK_RUN_DIR)
        .join(crate::runner::rundir::SUMMARY_FILE);
    if joint_walk.is_file() {
        writeln!(
            md,
            "## Level 2: the walk by continuous control (beyond the paper)\n"
        )?;
        md.push_str(&crate::levels::joint_walk_run::joint_walk_md(
            &read_summary(&joint_walk)?,
        ));
    }
    update_cost_md(&mut md, dir)?;
    curves_and_replays(&mut md, dir)?;
    Ok(md)
}

/// The mean wall time of one network update in the level's runs under `dir/sub`
/// (each run's `metrics.jsonl`, its archived attempts included), microseconds, and
/// how many updates it covers; None when no line timed an update.
pub fn update_cost(dir: &Path) -> Option<(f64, u64)> {
    let runs = std::fs::read_dir(dir).ok()?;
    let (mut sum, mut count) = (0.0, 0u64);
    for run in runs
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
    {
        for (file, _) in crate::runner::level::metrics_files(&run) {
            let Ok(text) = std::fs::read_to_string(&file) else {
                continue;
            };
            let mut before = 0u64;
            for line in text.lines() {
                let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
                    continue;
                };
                if v["kind"] != "train" {
                    continue;
                }
                let updates = v["updates"].as_u64().unwrap_or(before);
                let n = updates.saturating_sub(before);
                before = updates;
                if let Some(us) = v["update_us"].as_f64() {
                    sum += us * n as f64;
                    count += n;
                }
            }
        }
    }
    (count > 0).then(|| (sum / count as f64, count))
}

/// What one network update cost in this run, beside the paper's figures 10-11 (section 4.2.1:
/// "approximately 2 seconds" on an Intel Core i5, "around 0.002 seconds" on a GTX 580).
fn update_cost_md(md: &mut String, dir: &Path) -> Result<()> {
    let levels: Vec<(&str, (f64, u64))> =
        [("level 1 (poses)", "poses"), ("level 2 (walk)", "walk")]
            .into_iter()
            .filter_map(|(name, sub)| update_cost(&dir.join(sub)).map(|c| (name, c)))
            .collect();
    if levels.is_empty() {
        return Ok(());
    }
    writeln!(md, "## The cost of a network update (figures 10-11)\n")?;
    writeln!(
        md,
        "| level | mean wall time of one update | updates timed | paper |\n|---|---|---|---|"
    )?;
    for (name, (us, n)) in levels {
        writeln!(
            md,
            "| {name} | {us:.1} µs | {n} | about 2 s on a CPU (Core i5), 0.002 s on a GPU (GTX 580) |"
        )?;
    }
    writeln!(
        md,
        "\nOne update is a batch's forward and backward pass and an Adam step, timed in the \
         training loop on this machine, one core a run (`update_us` in each run's \
         `metrics.jsonl`).\n"
    )?;
    Ok(())
}

/// The activities' table, Markdown: each one's goal, its kept greedy episode, and its
/// trials from standing and harder ones (reached, falls, speed or rate of turning,
/// distance or angle).
pub fn activity_table(rows: &[crate::levels::activity::ActivitySummary]) -> String {
    let mut md = String::from(
        "| activity | goal | a greedy check reached it | 10 trials from standing: reached, falls, speed, mean | harder trials: reached, falls, speed, mean |\n| --- | --- | --- | --- | --- |\n",
    );
    for s in rows {
        let measure = s.activity.measure();
        let cell = |t: &crate::eval::trials::EvalSummary| {
            let speed = match measure {
                Measure::Angle => t
                    .turn_rate_deg_s
                    .map_or("-".to_owned(), |r| format!("{r:.1}°/s")),
                Measure::Height { .. } | Measure::Strokes => t
                    .mean_time_to_goal_s
                    .map_or("-".to_owned(), |v| format!("held in {v:.2} s")),
                Measure::Distance => t
                    .goal_speed_cm_s
                    .map_or("-".to_owned(), |v| format!("{v:.2} cm/s")),
            };
            let mean = match measure {
                Measure::Strokes => format!(
                    "{:.1} strokes, drift ≤ {:.1} cm",
                    t.mean_strokes,
                    100.0 * t.max_drift_m
                ),
                Measure::Height { .. } => format!(
                    "torso {:.1} cm, drift ≤ {:.1} cm",
                    100.0 * t.mean_torso_height_m,
                    100.0 * t.max_drift_m
                ),
                Measure::Angle => format!(
                    "turned {:.1}°, drift ≤ {:.1} cm",
                    t.mean_turned_deg,
                    100.0 * t.max_drift_m
                ),
                Measure::Distance => format!(
                    "{:.1} cm, yaw ≤ {:.1}°{}",
                    100.0 * t.mean_distance_m,
                    t.max_yaw_deg,
                    t.max_off_course_m.map_or(String::new(), |o| format!(
                        ", off the line ≤ {:.1} cm",
                        100.0 * o
                    ))
                ),
            };
            format!(
                "{}/{}, {} falls, {speed}, {mean}",
                t.reached_goal, t.trials, t.falls
            )
        };
        let goal = s.goal_words();
        let kept = match (s.reached, s.time_to_goal_s, s.kept_words()) {
            (true, Some(t), _) => format!("yes, {t:.2} s"),
            (_, _, Some(p)) => format!("no ({p})"),
            _ => "no".to_owned(),
        };
        // A mirror image's greedy check is its twin's.
        let kept = match s.mirror_of {
            Some(_) => format!("the mirror image of `{}`'s: {kept}", s.activity.mirrored()),
            None => kept,
        };
        let _ = writeln!(
            md,
            "| `{}` | {goal} | {kept} | {} | {} |",
            s.activity,
            cell(&s.trials),
            cell(&s.robust)
        );
    }
    md.push_str(
        "\nEach activity is its preset's `[activity.NAME]` over the library of level 1 (`gaitlab activity learn NAME`; one `[reproduce] mirrored` is its twin's mirror image instead, `gaitlab activity mirror`), judged by ground truth: a walk by the centre of mass's displacement in its direction with the feet kept within its limit of its line, a turn by the torso's yaw with each foot's drift from where it stood, a posture by the torso's height above the lower ankle held 1 s with both feet down (standing up starts from the crouch), the hello gesture by the right hand's strokes with both feet down; the harder trials start perturbed by up to 2° a joint, with sensor noise.\n\n",
    );
    md
}

/// The level-3 task's table, Markdown.
pub fn task_table(s: &crate::levels::goto::TaskRunSummary) -> String {
    let t = &s.trials;
    let names: Vec<&str> = s.actions.iter().map(|a| a.name()).collect();
    format!(
        "| actions | kept greedy check | markers reached (ground truth) | by the robot's own account | falls | mean time of a success | final distance, mean | final heading error, mean |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n| {} | {} | {}/{} | {} | {} | {} | {:.1} cm | {:.1}° |\n\nA marker 0.5-2 m away at any bearing, a heading to face there; each action runs a learned activity for {} s{} (`gaitlab task learn goto`). Trials start perturbed by up to 2° a joint and are judged by ground truth: within the reach of the marker, facing within the tolerance, no fall.\n\n",
        names.join(", "),
        s.kept_reached
            .map_or("none reached a marker".to_owned(), |[r, n]| format!(
                "{r} of {n} markers"
            )),
        t.successes,
        t.trials,
        t.reached_by_estimate,
        t.falls,
        t.mean_time_s
            .map_or("-".to_owned(), |v| format!("{v:.1} s")),
        100.0 * t.mean_final_distance_m,
        t.mean_heading_error_deg,
        s.option_s,
        match (s.settle_s > 0.0, s.resettle_after_s > 0.0) {
            (false, _) => String::new(),
            (true, false) => format!(
                ", after holding StandInit {} s when it changes the activity",
                s.settle_s
            ),
            (true, true) => format!(
                ", after holding StandInit {} s when it changes the activity or the \
                 activity has run {} s",
                s.settle_s, s.resettle_after_s
            ),
        },
    )
}

/// The robustness table with its protocol, Markdown.
pub fn robustness_md(t: &crate::gaits::robustness::RobustnessTable) -> String {
    let c = &t.trials;
    let mut md = format!(
        "{} trials a cell of {} s, a {} m course, the start perturbed by up to {}° a joint; \
         a push condition pushes the torso once a trial on the flat floor (0.1 s, at a random \
         time, forward, backward or sideways). Each cell: falls, trials that covered the \
         course, of the trials; mean speed, cm/s; mean largest heading deviation, degrees. \
         `gaitlab robustness GAIT... --trials N` measures any gait so.\n\n",
        c.trials, c.seconds, c.goal_distance_m, c.start_perturbation_deg
    );
    md.push_str(&t.markdown());
    md.push('\n');
    md
}

/// Renders one table with a writer into a string (writing to a `String` cannot fail).
fn rendered(write: impl FnOnce(&mut String) -> Result<()>) -> String {
    let mut md = String::new();
    write(&mut md).expect("writing into a String cannot fail");
    md
}

/// The fall module's table (section 4.2.2), Markdown.
pub fn fall_table(r: &FallReport) -> String {
    rendered(|md| fall_md(md, r))
}

/// The pose results and, for a robot with the NAO's joints, Table 2 (for another
/// robot, pose 1's angles by its own joints), Markdown.
pub fn pose_tables(s: &PosesSummary) -> String {
    rendered(|md| pose_md(md, s))
}

/// The walkers' cycles and how they walk open-loop, Markdown.
pub fn cycle_table(rows: &[CycleRow]) -> String {
    rendered(|md| {
        writeln!(
            md,
            "| action time | cycle (pose ids) | period | stride | duty factor (left, right) | speed | open-loop trials: reached, falls, speed, max yaw, cost of transport | harder trials: reached, falls |\n|---|---|---|---|---|---|---|---|"
        )?;
        for r in rows {
            let Some(c) = &r.cycle else {
                writeln!(
                    md,
                    "| {:.2} s | none: its actions neither repeat nor follow a loop, or it fell | - | - | - | - | - | - |",
                    r.action_time_s
                )?;
                continue;
            };
            let ids: Vec<String> = c.ids().iter().map(u8::to_string).collect();
            let trials = |s: &Option<crate::eval::trials::EvalSummary>, speed: bool| {
                s.as_ref().map_or("-".to_owned(), |s| {
                    let mut t =
                        format!("{}/{}, {}/{}", s.reached_goal, s.trials, s.falls, s.trials);
                    if speed {
                        t.push_str(&format!(
                            ", {}, {:.1}°, {}",
                            with_unit(s.goal_speed_cm_s, 2, "cm/s"),
                            s.max_yaw_deg,
                            opt(s.cost_of_transport, 3)
                        ));
                    }
                    t
                })
            };
            writeln!(
                md,
                "| {:.2} s | {} ({}) | {:.2} s | {:.1} cm | {:.0} %, {:.0} % | {:.2} cm/s | {} | {} |",
                r.action_time_s,
                ids.join(", "),
                c.exactness(),
                c.period_s,
                100.0 * c.stride_m,
                100.0 * c.duty_factor[0],
                100.0 * c.duty_factor[1],
                c.speed_cm_s,
                trials(&r.trials, true),
                trials(&r.robust, false),
            )?;
        }
        writeln!(
            md,
            "\nA walker's cycle is the pose sequence its greedy policy repeats in the second half of a run as long as the course's trials (`gaitlab walk cycle`): with a period, or, where a correction now and then shifts the phase, the loop of each pose's most frequent successor; open-loop, the cycle's poses are sent in turn from the standing state, without reading a sensor (`cycle:FILE`).\n"
        )?;
        Ok(())
    })
}

/// The randomised verify of a library: per pose, the trials that held.
pub fn robust_table(v: &RobustVerify) -> String {
    rendered(|md| {
        let c = &v.check;
        writeln!(
            md,
            "Each pose commanded as a step (no ramp) and held {} s, {} trials: even ones from StandInit, odd ones from the library's other found poses in turn; each trial's servo stiffness drawn within ±{} %, the robust trials' sensor noise. A trial holds if the robot stands throughout and the target is met by the readings averaged over the last {} s.\n",
            c.hold_s, c.trials, c.stiffness_pct, c.judge_s
        )?;
        writeln!(
            md,
            "| pose | found by level 1 | held | from StandInit | falls |\n|---|---|---|---|---|"
        )?;
        let found = |id: u8| v.library.pose.iter().any(|p| p.id == id && p.found);
        for r in &v.rows {
            writeln!(
                md,
                "| {} | {} | {}/{} | {}/{} | {} |",
                r.id,
                if found(r.id) { "yes" } else { "no" },
                r.held,
                r.trials,
                r.held_from_stand,
                r.from_stand,
                r.falls
            )?;
        }
        let holds = |r: &crate::eval::robust_poses::RobustRow| 10 * r.held >= 9 * r.trials;
        let of_found: Vec<_> = v.rows.iter().filter(|r| found(r.id)).collect();
        writeln!(
            md,
            "\n{} of the {} poses level 1 found hold in at least 90 % of their trials ({} of all {}; a pose not found is the configuration its run ended in, which level 2 does not use).\n",
            of_found.iter().filter(|r| holds(r)).count(),
            of_found.len(),
            v.rows.iter().filter(|r| holds(r)).count(),
            v.rows.len()
        )?;
        Ok(())
    })
}

/// Table 3 of a walk run with its ablation rows (if any), Markdown.
pub fn table_3(s: &WalkSummary, ablations: &[AblationRun]) -> String {
    rendered(|md| table_3_md(md, s, ablations))
}

/// Table 4 of a baseline run, Markdown.
pub fn table_4(modes: &[ModeSummary]) -> String {
    rendered(|md| table_4_md(md, modes))
}

fn fall_md(md: &mut String, r: &FallReport) -> Result<()> {
    writeln!(
        md,
        "| samples | held-out accuracy | precision | recall | warning before ground truth | inference |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|")?;
    writeln!(
        md,
        "| {} (paper: 790) | {:.2} % | {:.2} % | {:.2} % | {} s on average | {:.2} us (paper: < 0.2 s; NAOqi 3 s) |\n",
        r.samples,
        100.0 * r.accuracy,
        100.0 * r.precision,
        100.0 * r.recall,
        opt(r.mean_lead_s, 3),
        r.inference_us
    )?;
    Ok(())
}

fn pose_md(md: &mut String, s: &PosesSummary) -> Result<()> {
    writeln!(
        md,
        "| pose | foot | region x (cm) | region y (cm) | found | iterations | ZMP reached (cm) |\n|---|---|---|---|---|---|---|"
    )?;
    for p in &s.poses {
        let zmp = p.zmp_cm.map_or("no contact".to_owned(), |[x, y]| {
            format!("x {x:.2}, y {y:.2}")
        });
        let (foot, rx, ry) = s.target(p.id).map_or_else(
            || ("-".to_owned(), "-".to_owned(), "-".to_owned()),
            |t| {
                let r = |[a, b]: [f64; 2]| format!("[{a:+.2}, {b:+.2}]");
                (
                    format!("{:?}", t.foot).to_lowercase(),
                    r(t.region.x_cm),
                    r(t.region.y_cm),
                )
            },
        );
        writeln!(
            md,
            "| {} | {foot} | {rx} | {ry} | {} | {} | {zmp} |",
            p.id,
            if p.found { "yes" } else { "no" },
            p.iterations
        )?;
    }
    for k in &s.skipped {
        writeln!(
            md,
            "\nPose {} was not learned: it begins from pose {}'s posture (`pose_learning.start_from`), which this run did not find.",
            k.pose, k.from
        )?;
    }
    writeln!(
        md,
        "\n{} environment steps in {:.1} s of pose runs (summed over the runs, which share the cores).\n",
        s.env_steps, s.pose_run_seconds
    )?;
    let Some(p1) = s.poses.iter().find(|p| p.id == 1) else {
        return Ok(());
    };
    let nao_joints = TABLE_2
        .iter()
        .all(|r| p1.joint_deg.contains_key(r.left) && p1.joint_deg.contains_key(r.right));
    if !nao_joints {
        // Another robot: its own joints, without the paper's (the NAO's) values.
        writeln!(
            md,
            "### Angles of pose 1 (degrees)\n\nThe paper's Table 2 is the NAO's; this robot's joints, by its own names.\n"
        )?;
        writeln!(
            md,
            "| joint | degrees | joint | degrees |\n|---|---|---|---|"
        )?;
        for [a, b] in mirrored_pairs(p1.joint_deg.keys()) {
            let cell = |n: Option<&String>| {
                n.map_or("| | ".to_owned(), |n| {
                    format!("| {n} | {:.2} ", p1.joint_deg[n])
                })
            };
            writeln!(md, "{}{}|", cell(a), cell(b))?;
        }
        writeln!(md)?;
        return Ok(());
    }
    {
        writeln!(
            md,
            "### Table 2: angles of pose 1 (degrees), ours [paper]\n"
        )?;
        writeln!(
            md,
            "| joint | ours [paper] | joint | ours [paper] |\n|---|---|---|---|"
        )?;
        let v = |n: &str| opt(p1.joint_deg.get(n).copied(), 2);
        for r in TABLE_2 {
            writeln!(
                md,
                "| {} | {} [{:.2}] | {} | {} [{:.2}] |",
                r.left,
                v(r.left),
                r.left_deg,
                r.right,
                v(r.right),
                r.right_deg
            )?;
        }
        writeln!(md)?;
    }
    Ok(())
}

/// Joint names in rows of two: each left joint (`l_...`, `L...`) beside its right
/// mirror (`r_...`, `R...`), the joints without a side two to a row first.
fn mirrored_pairs<'a>(names: impl Iterator<Item = &'a String>) -> Vec<[Option<&'a String>; 2]> {
    let names: Vec<&String> = names.collect();
    let mirror = |n: &str| {
        if let Some(rest) = n.strip_prefix("l_") {
            Some(format!("r_{rest}"))
        } else {
            n.strip_prefix('L')
                .filter(|rest| rest.starts_with(|c: char| c.is_ascii_uppercase()))
                .map(|rest| format!("R{rest}"))
        }
    };
    let mut paired: Vec<&String> = Vec::new();
    let mut rows = Vec::new();
    for &n in &names {
        if let Some(&m) = mirror(n).and_then(|m| names.iter().find(|x| ***x == m)) {
            rows.push([Some(n), Some(m)]);
            paired.extend([n, m]);
        }
    }
    let single: Vec<&String> = names.into_iter().filter(|n| !paired.contains(n)).collect();
    let mut out: Vec<[Option<&String>; 2]> = single
        .chunks(2)
        .map(|c| [c.first().copied(), c.get(1).copied()])
        .collect();
    out.extend(rows);
    out
}

fn table_3_md(md: &mut String, s: &WalkSummary, ablations: &[AblationRun]) -> Result<()> {
    if s.distance_from == Some(DistanceFrom::Odometry) {
        return course_md(md, s);
    }
    let from = s
        .distance_from
        .map_or(String::new(), |f| format!(" {}", measured_from(f)));
    let cm = 100.0 * s.goal_distance_m;
    writeln!(
        md,
        "| action time | number of poses | list of poses | time to {cm:.0} cm (sonars{from}) | speed | body moved by then (ground truth) | iterations to converge | 10 trials of 5 s: reached {cm:.0} cm | falls | robust trials: falls |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|")?;
    let rows = s
        .walkers
        .iter()
        .map(|w| (w, String::new()))
        .chain(ablations.iter().flat_map(|a| {
            a.summary
                .walkers
                .iter()
                .map(|w| (w, format!(" {}", a.ablation.label())))
        }));
    for (w, added) in rows {
        let paper = if added.is_empty() {
            paper::table_3(w.action_time_s)
        } else {
            None
        };
        let (pl, pt, ps) = paper.map_or(("-".into(), "-".into(), "-".into()), |r| {
            (
                r.poses.to_owned(),
                format!("{:.3}", r.time_s),
                format!("{:.2}", r.speed_cm_s),
            )
        });
        let list: Vec<String> = w.poses_used.iter().map(u8::to_string).collect();
        // The paper's values in brackets; an ablation row has none of its own.
        let br = |paper: String| {
            if added.is_empty() {
                format!(" [{paper}]")
            } else {
                String::new()
            }
        };
        let paper_count = if pl == "-" { 0 } else { pl.split(',').count() };
        writeln!(
            md,
            "| {:.2} s{added} | {}{} | {}{} | {}{} | {}{} | {} | {}{} | {}/{} | {}/{}{} | {}/{} |",
            w.action_time_s,
            list.len(),
            br(paper_count.to_string()),
            if list.is_empty() {
                "not reached".to_owned()
            } else {
                list.join(", ")
            },
            br(pl.clone()),
            with_unit(w.time_to_goal_s, 3, "s"),
            br(format!("{pt} s")),
            with_unit(w.speed_cm_s, 2, "cm/s"),
            br(format!("{ps} cm/s")),
            w.truth_distance_m
                .map_or("-".to_owned(), |d| format!("{:.1} cm", 100.0 * d)),
            w.iterations_to_converge
                .map_or("-".to_owned(), |n| n.to_string()),
            br(TABLE_3_ITERATIONS.to_owned()),
            w.trials_reached,
            w.trials,
            w.falls,
            w.trials,
            br("0/10".to_owned()),
            w.robust_falls,
            w.robust_trials,
        )?;
    }
    writeln!(
        md,
        "\nThe time to {cm:.0} cm is the fastest greedy episode of training, by the sonars{from} (the paper reads them from the chest); the body's move by then (the torso's, ground truth) and the 10 trials of 5 s (the centre of mass's, ground truth) are not, so a lean toward the wall shows as a short move and no trial reaching {cm:.0} cm.\n\n{} environment steps in {:.1} s of walker runs (summed over the runs, which share the cores).\n",
        s.env_steps, s.walker_run_seconds
    )?;
    if !ablations.is_empty() {
        writeln!(
            md,
            "The rows marked `+` are ablations: the preset's level 2 at {:.2} s with one element added (the same library, seed and budget): the upright hold pays the goal only if the robot stays up 1 s with its torso within 5° of upright; the distance from the feet adds how far the sonars are ahead of the feet (forward kinematics), so that a lean covers nothing. Their time to the goal is measured as the row says; \"from the chest\" in the header is this preset's own.\n",
            crate::levels::ablation::ACTION_TIME_S,
        )?;
    }
    Ok(())
}

/// Level 2 on a course: what the kept greedy episode walked by odometry, and the
/// trials over the course by ground truth.
fn course_md(md: &mut String, s: &WalkSummary) -> Result<()> {
    let m = s.goal_distance_m;
    writeln!(
        md,
        "| action time | poses used | kept greedy episode (odometry) | its time to {m} m | iterations to walk on | trials: reached {m} m | speed over {m} m | mean distance | falls | max yaw | cost of transport | robust trials: reached, falls, mean distance |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    )?;
    for w in &s.walkers {
        let mut ids = w.poses_used.clone();
        ids.sort_unstable();
        ids.dedup();
        let ids: Vec<String> = ids.iter().map(u8::to_string).collect();
        writeln!(
            md,
            "| {:.2} s | {} | {} | {} | {} | {}/{} | {} | {:.2} m | {}/{} | {:.1}° | {} | {}/{}, {}/{}, {:.2} m |",
            w.action_time_s,
            if ids.is_empty() {
                "-".to_owned()
            } else {
                ids.join(", ")
            },
            with_unit(w.kept_distance_m, 2, "m"),
            with_unit(w.time_to_goal_s, 2, "s"),
            w.iterations_to_converge
                .map_or("-".to_owned(), |n| n.to_string()),
            w.trials_reached,
            w.trials,
            with_unit(w.trial_goal_speed_cm_s, 2, "cm/s"),
            w.trial_distance_m,
            w.falls,
            w.trials,
            w.trial_max_yaw_deg,
            opt(w.trial_cost_of_transport, 3),
            w.robust_reached,
            w.robust_trials,
            w.robust_falls,
            w.robust_trials,
            w.robust_distance_m,
        )?;
    }
    writeln!(
        md,
        "\nThe kept greedy episode is the training check that went furthest by odometry without a fall or a deviation (the fastest, once one finished the course); a walker is kept once it walks a quarter of the course. The trials (10 from the exact standing state, the robust ones with the start perturbed by up to 2° a joint and sensor noise) run the course's time limit and are measured by ground truth.\n\n{} environment steps in {:.1} s of walker runs (summed over the runs, which share the cores).\n",
        s.env_steps, s.walker_run_seconds
    )?;
    Ok(())
}

fn table_4_md(md: &mut String, modes: &[ModeSummary]) -> Result<()> {
    writeln!(
        md,
        "| mode | distance | time to it | speed | falls in the trials | sustained speed | planned speed | cost of transport | paper |\n|---|---|---|---|---|---|---|---|---|"
    )?;
    for m in modes {
        writeln!(
            md,
            "| {} | {:.0} cm | {} s | {} cm/s | {}/{} of {} s | {:.2} cm/s | {:.2} cm/s | {} | {} |",
            m.mode,
            100.0 * m.goal_distance_m,
            opt(m.time_to_goal_s, 3),
            opt(m.speed_cm_s, 2),
            m.falls,
            m.trials,
            m.trial_seconds,
            m.sustained_speed_cm_s,
            m.planned_speed_cm_s,
            opt(m.cost_of_transport, 3),
            m.paper.describe()
        )?;
    }
    writeln!(md)?;
    Ok(())
}

/// The learning curves and the replay pages present in the run directory.
fn curves_and_replays(md: &mut String, dir: &Path) -> Result<()> {
    let curves: Vec<&str> = ["poses", "walk"]
        .into_iter()
        .filter(|sub| dir.join(sub).join(crate::runner::curves::FILE).is_file())
        .collect();
    if !curves.is_empty() {
        writeln!(md, "## Learning curves\n")?;
        for sub in curves {
            let file = format!("{sub}/{}", crate::runner::curves::FILE);
            writeln!(md, "![{sub}]({file})\n")?;
        }
    }
    let mut pages: Vec<String> = ["walk", "baseline"]
        .iter()
        .filter_map(|sub| std::fs::read_dir(dir.join(sub)).ok())
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .map(|p| if p.is_dir() { p.join("replay.html") } else { p })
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
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joints_pair_with_their_mirror_and_the_rest_come_first() {
        let names: Vec<String> = [
            "head_pan", "l_knee", "LHand", "neck", "r_knee", "RHand", "l_el",
        ]
        .map(str::to_owned)
        .to_vec();
        let rows = mirrored_pairs(names.iter());
        let text: Vec<[&str; 2]> = rows
            .iter()
            .map(|r| r.map(|n| n.map_or("-", String::as_str)))
            .collect();
        assert_eq!(
            text,
            [
                ["head_pan", "neck"],
                ["l_el", "-"],
                ["l_knee", "r_knee"],
                ["LHand", "RHand"]
            ]
        );
    }
}
