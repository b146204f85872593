//! `gaitlab baseline`: the ZMP walking engine's Table 4 beside the paper's.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use gait_runs::baseline::{BaselineJob, BaselineRun, MODES, ModeSummary, run_baseline};
use gait_runs::eval::TrialConfig;
use gait_runs::preset::Preset;
use gait_runs::rundir::default_dir;

use crate::progress::Bars;

/// Options of `gaitlab baseline`.
#[derive(clap::Args, Debug)]
pub struct BaselineArgs {
    /// Walking mode; both when absent.
    #[arg(long, value_parser = ["normal", "fast"])]
    mode: Option<String>,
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
    let sim = gait_sim::SimConfig {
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
