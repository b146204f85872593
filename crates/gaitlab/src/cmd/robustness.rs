//! `gaitlab robustness GAIT...`: every gait on every terrain and push level.

use std::path::Path;

use anyhow::{Context, Result, bail};
use gait_runs::eval::TrialConfig;
use gait_runs::prelude::SensorNoise;
use gait_runs::preset::Preset;
use gait_runs::robustness::{RobustnessPlan, RobustnessTable, load_terrains, run_robustness};

use crate::progress::bar;

/// Options of `gaitlab robustness`.
#[derive(clap::Args, Debug)]
pub struct RobustnessArgs {
    /// The gaits: baseline:normal, baseline:fast, walker:DIR, cycle:FILE, ... (as `eval`).
    #[arg(required = true)]
    gaits: Vec<String>,
    /// Trials per gait and condition.
    #[arg(long, default_value_t = 20)]
    trials: usize,
    /// Simulated seconds per trial.
    #[arg(long, default_value_t = 30.0)]
    seconds: f64,
    /// The course, metres: a trial that covers it counts as a course.
    #[arg(long, default_value_t = 2.0)]
    goal: f64,
    /// The terrains (names or files; repeat the flag); default every shipped one.
    #[arg(long = "terrain")]
    terrains: Vec<String>,
    /// Push impulses, newton-seconds, each a condition on the flat floor (repeat the
    /// flag; `--push 0` for none).
    #[arg(long = "push", default_values_t = [1.0])]
    pushes: Vec<f64>,
    /// Largest random offset of each joint's target at the start, degrees.
    #[arg(long, default_value_t = 2.0)]
    perturb_deg: f64,
    /// Root seed of the trials.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Distance from the torso to the wall ahead, metres (default: each gait's own,
    /// else 0.8; a course of metres wants 3).
    #[arg(long)]
    wall_distance: Option<f64>,
    /// Seconds each pose of a `poses:` gait is held.
    #[arg(long, default_value_t = 0.15)]
    action_time: f64,
    /// Preset whose simulation settings to use.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Print the table as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `gaitlab robustness`.
pub fn run(robot_path: &Path, args: &RobustnessArgs) -> Result<()> {
    let trials = TrialConfig {
        trials: args.trials,
        seconds: args.seconds,
        goal_distance_m: args.goal,
        seed: args.seed,
        start_perturbation_deg: args.perturb_deg,
        noise: SensorNoise::default(),
        ..TrialConfig::default()
    };
    trials
        .validate()
        .context("--trials/--seconds/--goal/--perturb-deg")?;
    for &j in &args.pushes {
        if !(j.is_finite() && (0.0..=50.0).contains(&j)) {
            bail!("--push {j}: give an impulse in [0, 50] N·s");
        }
    }
    let robot = super::load_robot(robot_path)?;
    let (_, preset) = Preset::load(&args.preset)?;
    let plan = RobustnessPlan {
        gaits: args.gaits.clone(),
        terrains: load_terrains(&args.terrains)?,
        pushes_n_s: args.pushes.iter().copied().filter(|&j| j > 0.0).collect(),
        trials,
        wall_distance_m: args.wall_distance,
        action_time_s: args.action_time,
    };
    plan.validate()?;
    let cells = plan.gaits.len() * plan.conditions().len();
    let bar = bar(cells as u64, "robustness", "cells", args.json);
    let table = run_robustness(&robot, &preset, &plan, &|_| bar.inc(1))?;
    bar.finish_and_clear();
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&table)?);
    } else {
        print_table(&table);
    }
    Ok(())
}

fn print_table(t: &RobustnessTable) {
    let c = &t.trials;
    outln!(
        "robustness: {} trials of {} s a cell, a {} m course, start perturbed by {}°; per gait: falls, courses, mean speed (cm/s), mean largest yaw (deg)",
        c.trials,
        c.seconds,
        c.goal_distance_m,
        c.start_perturbation_deg
    );
    for (k, g) in t.gaits.iter().enumerate() {
        outln!("  [{}] {g}", k + 1);
    }
    let mut head = format!("  {:<16}", "condition");
    for k in 0..t.gaits.len() {
        head.push_str(&format!(" | {:^33}", format!("[{}]", k + 1)));
    }
    outln!("{head}");
    for cond in &t.conditions {
        let mut line = format!("  {:<16}", cond.label);
        for g in &t.gaits {
            match t.cell(g, &cond.label) {
                Some(cell) => line.push_str(&format!(
                    " | fell {:>3}/{:<3} {:>3} course {:>5.1} {:>4.1}°",
                    cell.falls,
                    cell.trials,
                    cell.reached_goal,
                    cell.mean_speed_cm_s,
                    cell.mean_max_yaw_deg
                )),
                None => line.push_str(&format!(" | {:^33}", "-")),
            }
        }
        outln!("{line}");
    }
}
