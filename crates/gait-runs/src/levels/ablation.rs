//! Table 3's ablation rows: the preset's level 2 with one element added at a time,
//! so that a reader sees what the paper's method lacks in this physics.
//!
//! The paper pays its walk goal when the sonars, on the chest, say 8 cm are covered;
//! a walker can earn that by leaning the chest toward the wall. Two elements close the
//! gap: the upright hold (the goal counts only if the robot stays up for 1 s with the
//! torso within 5° of upright, as `tuned` asks) and the distance measured from the
//! feet (the sonars' reading plus how far the sonars are ahead of the feet, by
//! forward kinematics). Each row trains the preset's walker at one action time with
//! the element added, the same library and seed; elements the preset already has are
//! not rows.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gait_robot::RobotModel;
use gait_tasks::{DistanceFrom, PoseLibrary, WalkTaskConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::levels::walk_run::{WalkJob, WalkSummary, run_walk};
use crate::runner::error::{Result, ResultExt};
use crate::runner::fall::FallModule;
use crate::runner::preset::Preset;
use crate::runner::progress::{Progress, Quiet};

/// The action time of the ablation rows, seconds: the paper's fastest, where its
/// walker leans most (0.4 s to 8 cm by the sonars with the body 5 cm on).
pub const ACTION_TIME_S: f64 = 0.10;

/// One element added to level 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ablation {
    /// The goal counts only if the robot stays up 1 s with its torso within 5° of
    /// upright and the distance still covered.
    UprightHold,
    /// The distance is measured from the feet.
    FromFeet,
    /// Both.
    Both,
}

impl Ablation {
    /// Every ablation, in the order of the table.
    pub const ALL: [Ablation; 3] = [Ablation::UprightHold, Ablation::FromFeet, Ablation::Both];

    /// Its row label.
    pub fn label(self) -> &'static str {
        match self {
            Ablation::UprightHold => "+ upright hold",
            Ablation::FromFeet => "+ distance from the feet",
            Ablation::Both => "+ both",
        }
    }

    /// Its folder inside a reproduction.
    pub fn dir(self, out: &Path) -> PathBuf {
        out.join(match self {
            Ablation::UprightHold => "ablation-upright-hold",
            Ablation::FromFeet => "ablation-from-feet",
            Ablation::Both => "ablation-both",
        })
    }

    /// The task with this element added.
    pub fn apply(self, task: &WalkTaskConfig) -> WalkTaskConfig {
        let mut t = task.clone();
        if matches!(self, Ablation::UprightHold | Ablation::Both) {
            t.goal_hold_s = 1.0;
            t.goal_upright_deg = Some(5.0);
        }
        if matches!(self, Ablation::FromFeet | Ablation::Both) {
            t.distance_from = DistanceFrom::Feet;
        }
        t
    }
}

/// The ablations that add something to `task` (a course by odometry has none: it
/// reads no sonar), each with the task it gives; an ablation that gives the same task
/// as an earlier one is left out.
pub fn ablations_of(task: &WalkTaskConfig) -> Vec<(Ablation, WalkTaskConfig)> {
    if task.distance_from == DistanceFrom::Odometry {
        return Vec::new();
    }
    let mut out: Vec<(Ablation, WalkTaskConfig)> = Vec::new();
    for a in Ablation::ALL {
        let t = a.apply(task);
        if t != *task && !out.iter().any(|(_, o)| *o == t) {
            out.push((a, t));
        }
    }
    out
}

/// An ablation row's result, as the report reads it.
#[derive(Debug, Clone)]
pub struct AblationRun {
    /// What was added.
    pub ablation: Ablation,
    /// Its walk run's summary.
    pub summary: WalkSummary,
}

/// What the ablations need.
pub struct AblationJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The preset whose level 2 is ablated.
    pub preset: &'a Preset,
    /// Its name.
    pub preset_name: &'a str,
    /// The poses level 2 acts with.
    pub library: &'a PoseLibrary,
    /// Where they were read from.
    pub library_path: &'a Path,
    /// Root seed.
    pub seed: u64,
    /// The reproduction's directory (each row in a folder of its own).
    pub out: &'a Path,
    /// The fall module.
    pub fall_module: &'a FallModule,
    /// Trials of the harder test.
    pub robust_trials: usize,
    /// Set by Ctrl-C.
    pub stop: Option<&'a AtomicBool>,
}

/// Trains and tries every ablation of the preset's level 2, in parallel, each a
/// `walk learn` run at [`ACTION_TIME_S`] in its folder (resumed if it is there).
pub fn run_ablations(job: &AblationJob<'_>, progress: &dyn Progress) -> Result<Vec<AblationRun>> {
    let rows = ablations_of(&job.preset.walk);
    progress.stage("ablations", rows.len() as u64, "walkers");
    let runs: Vec<Result<AblationRun>> = rows
        .into_par_iter()
        .map(|(ablation, walk)| {
            let mut preset = job.preset.clone();
            preset.walk = walk;
            let run = run_walk(
                WalkJob {
                    robot: job.robot,
                    preset: &preset,
                    preset_name: job.preset_name,
                    library: job.library,
                    library_path: job.library_path,
                    action_times_s: &[ACTION_TIME_S],
                    seed: job.seed,
                    out: &ablation.dir(job.out),
                    fall_module: Some(job.fall_module.clone()),
                    robust_trials: job.robust_trials,
                    stop: job.stop,
                },
                &Quiet,
            )
            .with_context(|| format!("the ablation {:?}", ablation.label()))?;
            progress.inc(1);
            Ok(AblationRun {
                ablation,
                summary: run.summary,
            })
        })
        .collect();
    progress.finish();
    runs.into_iter().collect()
}

/// The ablation rows a reproduction's folder holds, in table order.
pub fn read_ablations(out: &Path) -> Vec<AblationRun> {
    Ablation::ALL
        .iter()
        .filter_map(|&ablation| {
            let file = ablation.dir(out).join(crate::runner::rundir::SUMMARY_FILE);
            crate::runner::rundir::read_summary(&file)
                .ok()
                .map(|summary| AblationRun { ablation, summary })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_row_adds_what_the_task_lacks() {
        let paper = WalkTaskConfig::default();
        let rows = ablations_of(&paper);
        assert_eq!(rows.len(), 3);
        let (hold, feet, both) = (&rows[0].1, &rows[1].1, &rows[2].1);
        assert_eq!((hold.goal_hold_s, hold.goal_upright_deg), (1.0, Some(5.0)));
        assert_eq!(hold.distance_from, DistanceFrom::Chest);
        assert_eq!(feet.distance_from, DistanceFrom::Feet);
        assert_eq!(feet.goal_hold_s, 0.0);
        assert_eq!(
            (both.distance_from, both.goal_upright_deg),
            (DistanceFrom::Feet, Some(5.0))
        );
        // A task with the hold already has only the feet to add, once.
        let rows = ablations_of(hold);
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0].0, Ablation::FromFeet);
        // A course reads no sonar.
        let course = WalkTaskConfig {
            distance_from: DistanceFrom::Odometry,
            ..WalkTaskConfig::default()
        };
        assert!(ablations_of(&course).is_empty());
    }
}
