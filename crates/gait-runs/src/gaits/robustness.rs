//! The robustness table: every gait on every terrain and push level, measured alike.
//!
//! A *condition* is a terrain without pushes, or the flat floor with one push a trial
//! of a given impulse. Each (gait, condition) cell runs the same trials ([`evaluate`]
//! with the cell's terrain and push) and keeps what a user comparing gaits asks: how
//! many of the trials fell, how many covered the course, how fast, how far the heading
//! drifted. Cells run in parallel (rayon), each with a gait built for it.

use gait_robot::RobotModel;
use gait_sim::{SimConfig, Terrain};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::eval::trials::{EvalReport, TrialConfig, evaluate};
use crate::gaits::by_name::{GaitOptions, set_up_gait};
use crate::runner::error::{Result, ResultExt, RunError};
use crate::runner::preset::Preset;

/// What a robustness table runs.
#[derive(Debug, Clone)]
pub struct RobustnessPlan {
    /// The gaits, by name (`baseline:normal`, `walker:DIR`, `cycle:FILE`, ...).
    pub gaits: Vec<String>,
    /// The terrains, each a condition without pushes.
    pub terrains: Vec<Terrain>,
    /// Push impulses, newton-seconds: each a condition on the flat floor.
    pub pushes_n_s: Vec<f64>,
    /// The trials of every cell (its `push_n_s` is the condition's).
    pub trials: TrialConfig,
    /// The wall, metres ahead of the start; None: each gait's own, else the default.
    pub wall_distance_m: Option<f64>,
    /// Seconds each pose of a `poses:` gait is held.
    pub action_time_s: f64,
}

/// One condition: a terrain, and a push a trial or none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// A short label: the terrain's name, or `push 1 N·s`.
    pub label: String,
    /// The terrain.
    pub terrain: Terrain,
    /// The push of each trial, newton-seconds (0: none).
    pub push_n_s: f64,
}

/// One gait under one condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The gait's name.
    pub gait: String,
    /// The condition's label.
    pub condition: String,
    /// Trials run.
    pub trials: usize,
    /// Trials that ended in a fall.
    pub falls: usize,
    /// Trials that covered the goal distance.
    pub reached_goal: usize,
    /// Mean of the trials' mean speeds, cm/s.
    pub mean_speed_cm_s: f64,
    /// Mean over the trials of the largest heading deviation, degrees.
    pub mean_max_yaw_deg: f64,
    /// The largest heading deviation of any trial, degrees.
    pub max_yaw_deg: f64,
    /// Mean cost of transport over the trials that have one.
    pub cost_of_transport: Option<f64>,
}

/// The table: conditions down, gaits across.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustnessTable {
    /// The gaits, in the order given.
    pub gaits: Vec<String>,
    /// The conditions, terrains first, then pushes.
    pub conditions: Vec<Condition>,
    /// The trials of every cell.
    pub trials: TrialConfig,
    /// One cell per gait and condition, gait-major.
    pub cells: Vec<Cell>,
}

impl RobustnessTable {
    /// The cell of `gait` under the condition labelled `condition`.
    pub fn cell(&self, gait: &str, condition: &str) -> Option<&Cell> {
        self.cells
            .iter()
            .find(|c| c.gait == gait && c.condition == condition)
    }

    /// The table as markdown: one row per condition, falls, courses and speed per gait.
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        out.push_str("| condition |");
        for g in &self.gaits {
            out.push_str(&format!(" {g}: falls / courses / cm/s / yaw° |"));
        }
        out.push_str("\n| --- |");
        for _ in &self.gaits {
            out.push_str(" --- |");
        }
        out.push('\n');
        for c in &self.conditions {
            out.push_str(&format!("| {} |", c.label));
            for g in &self.gaits {
                match self.cell(g, &c.label) {
                    Some(cell) => out.push_str(&format!(
                        " {} / {} of {} / {:.1} / {:.1} |",
                        cell.falls,
                        cell.reached_goal,
                        cell.trials,
                        cell.mean_speed_cm_s,
                        cell.mean_max_yaw_deg
                    )),
                    None => out.push_str(" - |"),
                }
            }
            out.push('\n');
        }
        out
    }
}

impl RobustnessPlan {
    /// Checks the plan before any trial: its trials, and no gait, terrain or push
    /// given twice (the same cell would be computed twice, and the table's rows and
    /// columns are found by name).
    pub fn validate(&self) -> Result<()> {
        self.trials.validate()?;
        let twice = |what: &str, value: String, one: &str| {
            Err(RunError::argument(
                what,
                value,
                format!("given twice; each {what} is one {one} of the table"),
            ))
        };
        if let Some(k) = (1..self.gaits.len()).find(|&k| self.gaits[..k].contains(&self.gaits[k])) {
            return twice("gait", self.gaits[k].clone(), "column");
        }
        let names: Vec<&str> = self.terrains.iter().map(|t| t.name.as_str()).collect();
        if let Some(k) = (1..names.len()).find(|&k| names[..k].contains(&names[k])) {
            return twice("terrain", names[k].to_owned(), "row");
        }
        let pushes = &self.pushes_n_s;
        if let Some(k) = (1..pushes.len()).find(|&k| pushes[..k].contains(&pushes[k])) {
            return twice("push", format!("{} N·s", pushes[k]), "row");
        }
        Ok(())
    }

    /// The conditions: every terrain, then every push on the first flat terrain (or
    /// the robot file's floor when the plan has none).
    pub fn conditions(&self) -> Vec<Condition> {
        let flat = self
            .terrains
            .iter()
            .find(|t| t.is_plain())
            .cloned()
            .unwrap_or_default();
        let mut all: Vec<Condition> = self
            .terrains
            .iter()
            .map(|t| Condition {
                label: t.name.clone(),
                terrain: t.clone(),
                push_n_s: 0.0,
            })
            .collect();
        all.extend(self.pushes_n_s.iter().map(|&j| Condition {
            label: format!("push {j} N·s"),
            terrain: flat.clone(),
            push_n_s: j,
        }));
        all
    }
}

/// Runs every gait of `plan` under every condition. `progress` is called after each
/// cell (from the worker threads).
pub fn run_robustness(
    robot: &RobotModel,
    preset: &Preset,
    plan: &RobustnessPlan,
    progress: &(dyn Fn(&Cell) + Sync),
) -> Result<RobustnessTable> {
    plan.validate()?;
    let conditions = plan.conditions();
    let options = GaitOptions {
        seconds: plan.trials.seconds,
        action_time_s: plan.action_time_s,
        wall_distance_m: plan.wall_distance_m,
        command: None,
        activity: None,
    };
    // Every gait is built once up front, so that a bad name fails before any trial.
    for g in &plan.gaits {
        set_up_gait(g, robot, preset, &options)?;
    }
    let jobs: Vec<(&String, &Condition)> = plan
        .gaits
        .iter()
        .flat_map(|g| conditions.iter().map(move |c| (g, c)))
        .collect();
    let cells: Vec<Cell> = jobs
        .par_iter()
        .map(|&(g, c)| {
            let cell = run_cell(g, c, robot, preset, plan, &options)
                .with_context(|| format!("{g} on {}", c.label))?;
            progress(&cell);
            Ok(cell)
        })
        .collect::<Result<_>>()?;
    Ok(RobustnessTable {
        gaits: plan.gaits.clone(),
        conditions,
        trials: plan.trials.clone(),
        cells,
    })
}

fn run_cell(
    gait: &str,
    condition: &Condition,
    robot: &RobotModel,
    preset: &Preset,
    plan: &RobustnessPlan,
    options: &GaitOptions,
) -> Result<Cell> {
    let mut setup = set_up_gait(gait, robot, preset, options)?;
    let sim = SimConfig {
        terrain: condition.terrain.clone(),
        ..setup.sim
    };
    let trials = TrialConfig {
        push_n_s: condition.push_n_s,
        noise: sim.noise,
        ..plan.trials.clone()
    };
    let report = evaluate(setup.gait.as_mut(), robot, &sim, &trials, &mut |_| {})?;
    Ok(cell_of(gait, &condition.label, &report))
}

/// A cell's measures from an evaluation report.
pub fn cell_of(gait: &str, condition: &str, report: &EvalReport) -> Cell {
    let s = &report.summary;
    let n = report.rows.len().max(1) as f64;
    Cell {
        gait: gait.to_owned(),
        condition: condition.to_owned(),
        trials: s.trials,
        falls: s.falls,
        reached_goal: s.reached_goal,
        mean_speed_cm_s: s.mean_speed_cm_s,
        mean_max_yaw_deg: report.rows.iter().map(|r| r.max_yaw_deg).sum::<f64>() / n,
        max_yaw_deg: s.max_yaw_deg,
        cost_of_transport: s.cost_of_transport,
    }
}

/// The terrains of `names` (shipped names or files), read in order; for none, every
/// shipped terrain, the flat floor first (the row every other is read against).
pub fn load_terrains(names: &[String]) -> Result<Vec<Terrain>> {
    let names = if names.is_empty() {
        let mut all = crate::runner::data::shipped_terrains();
        all.sort_by_key(|n| n != "flat");
        all
    } else {
        names.to_vec()
    };
    names
        .iter()
        .map(|n| crate::runner::data::load_terrain(n))
        .collect()
}

/// The folder and file of a reproduction's robustness table.
pub const ROBUSTNESS_DIR: &str = "robustness";
/// The table, as JSON.
pub const ROBUSTNESS_FILE: &str = "robustness.json";

/// The gaits a reproduction's table runs: the baseline's forward modes, every walker of
/// `walk_dir` and every cycle extracted from one.
pub fn gaits_of_run(walk_dir: &std::path::Path) -> Result<Vec<String>> {
    let mut gaits: Vec<String> = crate::eval::baseline::COURSE_MODES
        .iter()
        .map(|m| format!("baseline:{m}"))
        .collect();
    let walkers = crate::levels::walk_run::walker_dirs(walk_dir)?;
    gaits.extend(walkers.iter().map(|d| format!("walker:{}", d.display())));
    gaits.extend(
        walkers
            .iter()
            .map(|d| d.join(crate::gaits::cycle::CYCLE_FILE))
            .filter(|f| f.is_file())
            .map(|f| format!("cycle:{}", f.display())),
    );
    Ok(gaits)
}

/// A reproduction's robustness table of `preset.robustness` into `out/robustness/`,
/// or read back when the file there holds the same gaits, conditions and trials.
/// Returns the table and whether it was read back.
pub fn robustness_of_run(
    out: &std::path::Path,
    robot: &RobotModel,
    preset: &Preset,
    seed: u64,
    progress: &dyn crate::runner::progress::Progress,
) -> Result<(RobustnessTable, bool)> {
    let r = &preset.robustness;
    let plan = RobustnessPlan {
        gaits: gaits_of_run(&out.join("walk"))?,
        terrains: load_terrains(&r.terrains).context("robustness.terrains")?,
        pushes_n_s: r.pushes_n_s.iter().copied().filter(|&j| j > 0.0).collect(),
        trials: TrialConfig {
            trials: r.trials,
            seconds: r.seconds,
            goal_distance_m: r.goal_distance_m,
            seed,
            start_perturbation_deg: r.start_perturbation_deg,
            noise: preset.sim.noise,
            ..TrialConfig::default()
        },
        // Every gait before the preset's wall: the walkers' own for a course.
        wall_distance_m: Some(preset.sim.wall_distance_m),
        // No `poses:` gait runs here; the `eval` default.
        action_time_s: 0.15,
    };
    let file = out.join(ROBUSTNESS_DIR).join(ROBUSTNESS_FILE);
    if let Ok(old) = crate::runner::rundir::read_summary::<RobustnessTable>(&file)
        && old.gaits == plan.gaits
        && old.trials == plan.trials
        && old.conditions == plan.conditions()
    {
        return Ok((old, true));
    }
    let cells = plan.gaits.len() * plan.conditions().len();
    progress.stage("robustness", cells as u64, "cells");
    let table = run_robustness(robot, preset, &plan, &|_| progress.inc(1))?;
    progress.finish();
    std::fs::create_dir_all(file.parent().expect("a folder")).map_err(crate::runner::error::io(
        "creating",
        &out.join(ROBUSTNESS_DIR),
    ))?;
    crate::runner::rundir::write_json(&file, &table)?;
    Ok((table, false))
}
