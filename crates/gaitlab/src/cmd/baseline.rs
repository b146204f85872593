//! `gaitlab baseline`: the ZMP walking engine's Table 4 beside the paper's.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use gait_walk::WalkSettings;
use gaitlab::baseline::{BaselineRow, MODES, table_row};
use gaitlab::eval::TrialConfig;
use gaitlab::preset::Preset;
use gaitlab::progress;
use gaitlab::rundir::{default_dir, write_json};
use serde::Serialize;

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

/// What `summary.json` holds per mode.
#[derive(Serialize)]
struct ModeSummary<'a> {
    mode: &'a str,
    time_to_8cm_s: Option<f64>,
    speed_cm_s: Option<f64>,
    sustained_speed_cm_s: f64,
    falls: usize,
    trials: usize,
    trial_seconds: f64,
    deviations: usize,
    planned_speed_cm_s: f64,
    paper: gaitlab::baseline::PaperRow,
}

/// Runs `gaitlab baseline`.
pub fn run(robot_path: &Path, args: &BaselineArgs) -> Result<()> {
    let mut config = TrialConfig {
        trials: args.trials,
        seconds: args.seconds,
        seed: args.seed,
        start_perturbation_deg: args.perturb_deg,
        ..TrialConfig::default()
    };
    config
        .validate()
        .context("--trials/--seconds/--perturb-deg")?;
    let robot = super::load_robot(robot_path)?;
    let (preset_name, preset) = Preset::load(&args.preset)?;
    // The preset's sensor noise, if any, applies to the trials too.
    config.noise = preset.sim.noise;
    let sim = gait_sim::SimConfig {
        wall_distance_m: args.wall_distance,
        ..preset.sim
    };
    sim.validate().context("--wall-distance")?;
    let modes: Vec<&str> = match &args.mode {
        Some(m) => vec![m.as_str()],
        None => MODES.to_vec(),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_dir("baseline", &preset_name, args.seed));
    let bar = progress::bar(
        (modes.len() * config.trials) as u64,
        "baseline",
        "trials",
        args.json,
    );
    let mut rows: Vec<BaselineRow> = Vec::new();
    for mode in &modes {
        bar.set_message(mode.to_string());
        rows.push(table_row(mode, &robot, &sim, &config, &mut |_| bar.inc(1))?);
    }
    bar.finish_and_clear();
    // A list in the order run, each naming its mode (`gaitlab report` reads it so).
    let summary: Vec<ModeSummary> = rows
        .iter()
        .map(|r| ModeSummary {
            mode: &r.mode,
            time_to_8cm_s: r.time_to_8cm_s,
            speed_cm_s: r.speed_cm_s,
            sustained_speed_cm_s: r.sustained_speed_cm_s,
            falls: r.falls,
            trials: r.trials,
            trial_seconds: r.trial_seconds,
            deviations: r.deviations,
            planned_speed_cm_s: r.planned_speed_cm_s,
            paper: r.paper,
        })
        .collect();
    let summary_file = out.join("summary.json");
    let trials_file = out.join("trials.json");
    let config_file = out.join("config.json");
    let settings: BTreeMap<&str, &WalkSettings> = rows
        .iter()
        .map(|r| (r.mode.as_str(), &r.settings))
        .collect();
    let record = serde_json::json!({
        "gaitlab": env!("CARGO_PKG_VERSION"),
        "engine": gait_sim::World::engine_version(),
        "robot": robot.name,
        "preset": preset_name,
        "sim": sim,
        "trials": config,
        "walk": settings,
    });
    write_json(&config_file, &record)?;
    write_json(&summary_file, &summary)?;
    write_json(
        &trials_file,
        &rows.iter().map(|r| &r.report).collect::<Vec<_>>(),
    )?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_table(&rows);
        println!(
            "wrote {} (Table 4), {} (every trial) and {} (settings)",
            summary_file.display(),
            trials_file.display(),
            config_file.display()
        );
    }
    Ok(())
}

fn print_table(rows: &[BaselineRow]) {
    let opt = |v: Option<f64>, p: usize| v.map_or("-".to_owned(), |v| format!("{v:.p$}"));
    println!(
        "Table 4: the ZMP preview-control baseline in simulation, beside NAOqi's walk (the paper)"
    );
    println!(
        "  mode    distance  time (s)       speed (cm/s)     falls              sustained  planned"
    );
    println!(
        "                    ours   paper   ours    paper    ours    paper      cm/s       cm/s"
    );
    for r in rows {
        let paper_falls = r
            .paper
            .falls_in_10
            .map_or("-".to_owned(), |f| format!("{f}/10"));
        println!(
            "  {:6}  {:4.0} cm   {:>5}  {:5.2}   {:>6}  {:6.3}   {:>2}/{:<3}  {:>5}      {:6.2}     {:5.2}",
            r.mode,
            r.distance_cm,
            opt(r.time_to_8cm_s, 2),
            r.paper.time_s,
            opt(r.speed_cm_s, 2),
            r.paper.speed_cm_s,
            r.falls,
            r.trials,
            paper_falls,
            r.sustained_speed_cm_s,
            r.planned_speed_cm_s,
        );
    }
    println!(
        "  (falls in {} trials of {} s; time from the command, StandInit transition included)",
        rows[0].trials, rows[0].trial_seconds
    );
}
