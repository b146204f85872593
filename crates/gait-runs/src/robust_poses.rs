//! `poses verify --trials N`: whether each pose of a library holds when it is
//! commanded as a step (no ramp) and held 5 s, from StandInit and from the library's
//! other poses, with each trial's servo stiffness drawn within ±10 % and the walkers'
//! robust sensor noise. A pose a gait can build on lands there however it is reached
//! and whatever the servos are like today.

use gait_env::derive_seed_indexed;
use gait_robot::{Joints, RobotModel};
use gait_sim::{SimConfig, World};
use gait_tasks::{PoseLibrary, PoseTarget};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Result, RunError};
use crate::eval::drawn_stiffness;
use crate::preset::Preset;
use crate::walk_run::ROBUST_NOISE;

/// How a randomised check runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustCheck {
    /// Trials per pose: even ones start from StandInit, odd ones from another pose of
    /// the library (in turn).
    pub trials: usize,
    /// Seconds the pose is held after its step command. Default 5.
    pub hold_s: f64,
    /// Each trial's servo stiffness drawn within this many percent. Default 10.
    pub stiffness_pct: f64,
    /// Seconds the preceding pose is held before the step to the checked one.
    /// Default 1.
    pub before_s: f64,
    /// The region is judged on the ZMP averaged over this last stretch of the hold,
    /// seconds (the FSR noise of one reading is a few millimetres). Default 0.5.
    pub judge_s: f64,
    /// Root seed.
    pub seed: u64,
}

impl RobustCheck {
    /// `trials` trials a pose with the settings the gait-cycle work asks for.
    pub fn new(trials: usize, seed: u64) -> RobustCheck {
        RobustCheck {
            trials,
            hold_s: 5.0,
            stiffness_pct: 10.0,
            before_s: 1.0,
            judge_s: 0.5,
            seed,
        }
    }
}

/// How one pose fared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustRow {
    /// The pose id.
    pub id: u8,
    /// Trials run.
    pub trials: usize,
    /// Trials in which it held: the robot stood throughout and the target foot's
    /// averaged ZMP ended inside the region.
    pub held: usize,
    /// Of those, the trials that started from StandInit.
    pub held_from_stand: usize,
    /// Trials that started from StandInit.
    pub from_stand: usize,
    /// Trials that fell.
    pub falls: usize,
}

/// Checks every pose of `lib`, in parallel over the poses.
pub fn verify_robust(
    robot: &RobotModel,
    preset: &Preset,
    lib: &PoseLibrary,
    check: &RobustCheck,
) -> Result<Vec<RobustRow>> {
    if !(1..=10_000).contains(&check.trials) {
        return Err(RunError::argument(
            "--trials",
            check.trials,
            "give 1 to 10000 trials",
        ));
    }
    let poses: Vec<Joints<f64>> = lib
        .pose
        .iter()
        .map(|p| p.targets(robot))
        .collect::<std::result::Result<_, _>>()?;
    lib.pose
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let target = PoseTarget {
                id: p.id,
                foot: p.foot,
                region: p.region,
            };
            let mut row = RobustRow {
                id: p.id,
                trials: check.trials,
                held: 0,
                held_from_stand: 0,
                from_stand: 0,
                falls: 0,
            };
            for k in 0..check.trials {
                let seed =
                    derive_seed_indexed(check.seed, &format!("robust-pose-{}", p.id), k as u64);
                // Even trials from StandInit, odd ones from the other poses in turn.
                let before = (k % 2 == 1 && poses.len() > 1)
                    .then(|| (i + 1 + (k / 2) % (poses.len() - 1)) % poses.len());
                let (stood, inside) = trial(
                    robot,
                    preset,
                    check,
                    seed,
                    before.map(|b| &poses[b]),
                    &poses[i],
                    target,
                )?;
                row.from_stand += usize::from(before.is_none());
                row.falls += usize::from(!stood);
                if stood && inside {
                    row.held += 1;
                    row.held_from_stand += usize::from(before.is_none());
                }
            }
            Ok(row)
        })
        .collect()
}

/// One trial: a world of this trial's servos and noise, the preceding pose (if any)
/// held, then a step to `goal` held `hold_s`; whether the robot stood and the ZMP ended
/// inside the region.
fn trial(
    robot: &RobotModel,
    preset: &Preset,
    check: &RobustCheck,
    seed: u64,
    before: Option<&Joints<f64>>,
    goal: &Joints<f64>,
    target: PoseTarget,
) -> Result<(bool, bool)> {
    let sim = SimConfig {
        servo_stiffness_scale: drawn_stiffness(
            preset.sim.servo_stiffness_scale,
            check.stiffness_pct,
            seed,
        ),
        noise: ROBUST_NOISE,
        seed,
        ..preset.sim.clone()
    };
    let mut world = World::new(robot, sim)?;
    if let Some(b) = before {
        world.set_targets_clamped(b);
        world.run_for(check.before_s)?;
    }
    world.set_targets_clamped(goal);
    let chunk = world.config().steps_near(gait_tasks::CHECK_EVERY_S);
    let checks = ((check.hold_s / gait_tasks::CHECK_EVERY_S).round() as usize).max(1);
    let judged = ((check.judge_s / gait_tasks::CHECK_EVERY_S).round() as usize).clamp(1, checks);
    let (mut stood, mut sum, mut n) = (true, [0.0; 2], 0);
    for c in 0..checks {
        world.step_n(chunk)?;
        stood &= !world.ground_truth().fell;
        if c + judged >= checks
            && let Some([x, y]) = world.sense().zmp[target.foot.index()]
        {
            sum = [sum[0] + x, sum[1] + y];
            n += 1;
        }
    }
    let inside = n == judged
        && target
            .region
            .contains([100.0 * sum[0] / n as f64, 100.0 * sum[1] / n as f64]);
    Ok((stood, inside))
}
