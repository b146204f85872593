//! A walk level's greedy checks: with `walk_learning.check_perturbed_episodes`, a
//! check that reaches the goal also runs perturbed starts, and each one it misses
//! ranks it below any check that missed fewer.

use std::path::Path;

use gait_env::ActionMask;
use gait_learn::{LearnError, Policy};
use gait_robot::RobotModel;
use gait_runs::fall::FallChoice;
use gait_runs::level::{Level, Purpose};
use gait_runs::preset::Preset;
use gait_runs::walk::WalkLevel;
use gait_tasks::activity::SIT_DOWN;
use gait_tasks::{LibraryPose, PoseLibrary, WalkTaskConfig};

fn nao() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

/// StandInit (action 0) and a squat of 55° more knee (action 1, pose 24).
fn squat_library(robot: &RobotModel) -> PoseLibrary {
    let stand = LibraryPose {
        id: 1,
        foot: gait_tasks::Side::Left,
        region: gait_tasks::PoseRegion {
            x_cm: [-1.0, 1.0],
            y_cm: [-1.0, 1.0],
        },
        step: None,
        torso_cm: None,
        hand: None,
        found: true,
        iterations: 0,
        zmp_cm: None,
        joint_deg: LibraryPose::joint_deg_from(robot, &robot.stand_init),
    };
    let mut t = robot.stand_init;
    for leg in robot.legs {
        t[leg.knee_pitch] += 55f64.to_radians();
        t[leg.hip_pitch] -= 27.5f64.to_radians();
        t[leg.ankle_pitch] -= 27.5f64.to_radians();
    }
    let squat = LibraryPose {
        id: 24,
        joint_deg: LibraryPose::joint_deg_from(robot, &t),
        ..stand.clone()
    };
    PoseLibrary {
        robot: robot.name.clone(),
        preset: "test".into(),
        pose: vec![stand, squat],
        mirrored: false,
    }
}

/// Squats for its first `calls` actions (the nominal episode), then stands.
struct SquatOnce {
    calls: usize,
}

impl Policy for SquatOnce {
    fn act(&mut self, _observation: &[f32], _mask: &ActionMask) -> usize {
        let squat = self.calls > 0;
        self.calls = self.calls.saturating_sub(1);
        usize::from(squat)
    }
    fn save(&self, _path: &Path) -> Result<(), LearnError> {
        Ok(())
    }
}

/// Always squats.
struct Squat;

impl Policy for Squat {
    fn act(&mut self, _observation: &[f32], _mask: &ActionMask) -> usize {
        1
    }
    fn save(&self, _path: &Path) -> Result<(), LearnError> {
        Ok(())
    }
}

#[test]
fn a_check_that_misses_perturbed_starts_ranks_below_one_that_does_not() {
    let robot = nao();
    let library = squat_library(&robot);
    let (_, mut preset) = Preset::load("activities").unwrap();
    let task = WalkTaskConfig {
        max_episode_s: Some(3.0),
        ..preset.activity_task(SIT_DOWN).unwrap()
    };
    let check = |preset: &Preset, policy: &mut dyn Policy| {
        let mut level = WalkLevel::with_task(
            &robot,
            preset,
            &library,
            &FallChoice::GroundTruth,
            task.clone(),
        );
        let mut env = level.make_env(Purpose::Check).unwrap();
        level.check(policy, &mut env, 7).unwrap()
    };
    preset.walk_learning.check_perturbed_episodes = 0;
    let nominal = check(&preset, &mut Squat);
    assert!(nominal.success && nominal.outcome.reached, "{nominal:?}");
    let calls = nominal.outcome.actions.len();

    preset.walk_learning.check_perturbed_episodes = 3;
    // A squat sits from every start perturbed by 2°: its check is the nominal one.
    let sure = check(&preset, &mut Squat);
    assert_eq!(sure.score, nominal.score);
    assert_eq!(sure.outcome.actions, nominal.outcome.actions);
    // One that sits from the nominal start only misses the three: still a success,
    // ranked below any check that missed fewer.
    let lucky = check(&preset, &mut SquatOnce { calls });
    assert!(lucky.success, "{lucky:?}");
    assert_eq!(lucky.outcome.actions, nominal.outcome.actions);
    assert_eq!(lucky.score, nominal.score + 3.0 * 5e3);
    // Yet it ranks before any check that did not reach the goal, which scores 1e6
    // and more (a walk that walked on only): perturbed starts rank finishers.
    assert!(lucky.score < 1e6, "{lucky:?}");
    // Standing misses the goal: no success, whatever the perturbed starts.
    let missed = check(&preset, &mut SquatOnce { calls: 0 });
    assert!(!missed.success && missed.score < 1e7, "{missed:?}");
}
