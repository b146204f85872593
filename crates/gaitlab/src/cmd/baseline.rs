//! `gaitlab baseline`: the ZMP walking engine's Table 4 beside the paper's.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use gait_runs::baseline::load::{LoadReport, joint_load};
use gait_runs::baseline::{BaselineJob, BaselineRun, MODES, ModeSummary, gait_named, run_baseline};
use gait_runs::eval::TrialConfig;
use gait_runs::preset::Preset;
use gait_runs::rundir::default_dir;

use crate::progress::Bars;

/// Options of `gaitlab baseline`.
#[derive(clap::Args, Debug)]
pub struct BaselineArgs {
    /// Walking mode of Table 4; both when absent. (The closed-loop modes, which
    /// have no row in the paper, run through `eval baseline:MODE` and --joint-load.)
    #[arg(long, value_parser = MODES)]
    mode: Option<String>,
    /// Instead of Table 4: what the walk asks of each leg motor over steady steps
    /// (commanded and measured speed, servo torque, against the ratings); a mode
    /// (normal, fast, steady, quick, brisk, side, turn) or a FILE.toml of walk settings,
    /// given once or more.
    #[arg(long, value_name = "MODE|FILE.toml")]
    joint_load: Vec<String>,
    /// The window of --joint-load, seconds after the command: FROM,TO.
    #[arg(
        long,
        value_name = "FROM,TO",
        default_value = "2,4.4",
        requires = "joint_load"
    )]
    window: String,
    /// Trials per mode (the paper: 10).
    #[arg(long, default_value_t = 10)]
    trials: usize,
    /// Simulated seconds per trial (the paper: 5).
    #[arg(long, default_value_t = 5.0)]
    seconds: f64,
    /// Largest random offset of each joint's target at the start, degrees: without
    /// it every trial of the (deterministic) engine would be the same.
    #[arg(long, default_value_t = 2.0)]
    perturb_deg: f64,
    /// Root seed of the trials.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Preset whose simulation settings to use.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Distance from the torso to the wall ahead, metres (the sonars' obstacle).
    #[arg(long, default_value_t = 0.8)]
    wall_distance: f64,
    /// Run directory (default runs/baseline-<preset>-seed<seed>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `gaitlab baseline`.
pub fn run(robot_path: &Path, args: &BaselineArgs) -> Result<()> {
    if !args.joint_load.is_empty() {
        return run_joint_load(robot_path, args);
    }
    let mut trials = TrialConfig {
        trials: args.trials,
        seconds: args.seconds,
        seed: args.seed,
        start_perturbation_deg: args.perturb_deg,
        ..TrialConfig::default()
    };
    trials
        .validate()
        .context("--trials/--seconds/--perturb-deg")?;
    let robot = super::load_robot(robot_path)?;
    let (preset_name, preset) = Preset::load(&args.preset)?;
    // The preset's sensor noise, if any, applies to the trials too.
    trials.noise = preset.sim.noise;
    let sim = gait_runs::prelude::SimConfig {
        wall_distance_m: args.wall_distance,
        ..preset.sim
    };
    sim.validate().context("--wall-distance")?;
    let modes: Vec<String> = match &args.mode {
        Some(m) => vec![m.clone()],
        None => MODES.iter().map(|m| m.to_string()).collect(),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_dir("baseline", &preset_name, args.seed));
    let job = BaselineJob {
        robot: &robot,
        preset_name: &preset_name,
        sim: &sim,
        trials,
        modes,
        out: &out,
    };
    let run = run_baseline(&job, &Bars::new(args.json))?;
    if args.json {
        let summary: Vec<&ModeSummary> = run.rows.iter().map(|r| &r.summary).collect();
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_summary(&run, &out);
    }
    Ok(())
}

/// Prints Table 4 and where the files went.
pub fn print_summary(run: &BaselineRun, out: &Path) {
    let modes: Vec<ModeSummary> = run.rows.iter().map(|r| r.summary.clone()).collect();
    outln!(
        "Table 4: the ZMP preview-control baseline in simulation, beside NAOqi's walk (the paper)\n"
    );
    out!("{}", gait_runs::report::table_4(&modes));
    outln!(
        "wrote {}/summary.json (Table 4), {}/trials.json (every trial), {}/config.json (settings) and {} replays (replay-MODE.html)",
        out.display(),
        out.display(),
        out.display(),
        run.replays.len()
    );
}

/// `gaitlab baseline --joint-load`: each walk's leg motor load, as a table or JSON.
fn run_joint_load(robot_path: &Path, args: &BaselineArgs) -> Result<()> {
    let robot = super::load_robot(robot_path)?;
    let (_, preset) = Preset::load(&args.preset)?;
    let window: Vec<f64> = args
        .window
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()
        .filter(|w: &Vec<f64>| w.len() == 2 && w[0] >= 0.0 && w[1] > w[0])
        .with_context(|| {
            format!(
                "--window {:?}: expected FROM,TO seconds, FROM < TO",
                args.window
            )
        })?;
    let sim = gait_runs::prelude::SimConfig {
        wall_distance_m: args.wall_distance.max(3.0),
        ..preset.sim
    };
    let mut reports = Vec::new();
    for name in &args.joint_load {
        let mut gait = gait_named(name, &robot, window[1] + 1.0)
            .with_context(|| format!("--joint-load {name}"))?;
        reports.push(joint_load(&mut gait, &robot, &sim, window[0], window[1])?);
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&reports)?);
    } else {
        for r in &reports {
            print_load(r);
        }
    }
    Ok(())
}

/// One walk's load table.
fn print_load(r: &LoadReport) {
    outln!(
        "{}: leg motors from {:.1} to {:.1} s after the command{}",
        r.gait,
        r.window_s[0],
        r.window_s[1],
        if r.fell { " (fell before the end)" } else { "" }
    );
    outln!(
        "  joint             commanded  measured  rating   torque  rms     rating  at limit  lag\n                    rad/s      rad/s     rad/s    N·m     N·m     N·m     %         deg"
    );
    for j in &r.joints {
        let rating = j
            .speed_rating_rad_s
            .map_or_else(|| "-".to_owned(), |v| format!("{v:.2}"));
        outln!(
            "  {:<16}  {:>9.2}  {:>8.2}  {:>6}  {:>7.2}  {:>6.2}  {:>6.2}  {:>8.1}  {:>5.1}",
            j.joint,
            j.commanded_rad_s,
            j.measured_rad_s,
            rating,
            j.torque_nm,
            j.torque_rms_nm,
            j.torque_rating_nm,
            j.saturated_pct,
            j.lag_rad.to_degrees()
        );
    }
}
