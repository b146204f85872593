//! The level runner over a level with box actions (Pendulum-v1) and the
//! cross-entropy method: the same loop, checks, resume and read-back as the
//! discrete levels, with no line of the runner naming the learner.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use gait_env::classic::{Pendulum, pendulum_v1};
use gait_env::{BoxSpace, Env, NoMask, TimeLimit, check_env};
use gait_learn::cem::CemConfig;
use gait_learn::{BoxPolicy, LearnerConfig, Policy};
use gait_runs::Result;
use gait_runs::level::{Check, Keep, Learned, Level, LevelPlan, LevelRun, Purpose, run_level};
use gait_runs::progress::{Progress, Quiet};

type PendulumEnv = TimeLimit<Pendulum>;

/// Swing the pendulum up and hold it: a check is one episode's return; a run
/// keeps the best, and counts a success from `goal_return` on.
struct SwingUp {
    goal_return: f64,
}

/// Episodes a check averages over (seeds `seed..seed + 5`).
const CHECK_EPISODES: u64 = 5;

impl Level for SwingUp {
    type Env = PendulumEnv;
    type Outcome = f64;
    type Result = (Option<f64>, u64, f64);

    fn seed_label(&self) -> &'static str {
        "swing-up"
    }
    fn result_file(&self) -> &'static str {
        "result.json"
    }
    fn policy_file(&self) -> &'static str {
        "policy.safetensors"
    }
    fn keep(&self) -> Keep {
        Keep::Best
    }
    fn describe(&self) -> String {
        "swing up".into()
    }
    fn make_env(&self, _purpose: Purpose) -> Result<PendulumEnv> {
        Ok(pendulum_v1())
    }
    fn check(
        &mut self,
        policy: &mut dyn Policy<BoxSpace>,
        env: &mut PendulumEnv,
        seed: u64,
    ) -> Result<Check<f64>> {
        let mut total = 0.0;
        for k in 0..CHECK_EPISODES {
            let mut obs = env.reset(Some(seed + k))?;
            loop {
                let step = env.step(policy.act(&obs, &NoMask))?;
                total += f64::from(step.reward.total());
                if step.done() {
                    break;
                }
                obs = step.observation;
            }
        }
        let mean = total / CHECK_EPISODES as f64;
        Ok(Check {
            success: mean >= self.goal_return,
            rejected: false,
            score: -mean,
            outcome: mean,
        })
    }
    fn gait(
        _dir: &Path,
        _robot: &gait_robot::RobotModel,
    ) -> Result<Box<dyn gait_runs::eval::Gait>> {
        Err(gait_runs::RunError::Internal {
            what: "a pendulum is no gait",
        })
    }
    fn result(&self, learned: Learned<f64>) -> Self::Result {
        (
            learned.kept.map(|k| k.outcome),
            learned.steps,
            learned.last.outcome,
        )
    }
}

fn plan() -> LevelPlan {
    LevelPlan {
        learner: LearnerConfig::Cem(CemConfig {
            total_steps: 1_600_000,
            hidden: vec![16],
            population: 64,
            elite_fraction: 0.25,
            initial_std: 1.0,
            min_std: 0.02,
            episodes_per_candidate: 4,
        }),
        check_every_steps: 400_000,
        restart_every_steps: 0,
        seed: 3,
    }
}

fn fresh(name: &str) -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::Builder::new()
        .prefix(&format!("gait-runs-level-box-{name}-"))
        .tempdir()
        .unwrap();
    let dir = root.path().join(name);
    (root, dir)
}

/// Sets the stop flag once `after` environment steps have been reported.
struct StopAfter<'a> {
    after: u64,
    seen: AtomicU64,
    stop: &'a AtomicBool,
}

impl Progress for StopAfter<'_> {
    fn stage(&self, _: &str, _: u64, _: &str) {}
    fn inc(&self, n: u64) {
        if self.seen.fetch_add(n, Ordering::SeqCst) + n >= self.after {
            self.stop.store(true, Ordering::SeqCst);
        }
    }
    fn finish(&self) {}
    fn note(&self, _: &str) {}
}

/// A random policy's mean return on the same five check episodes.
fn random_return() -> f64 {
    let mut env = pendulum_v1();
    let mut rng = gait_env::derive_rng(9, "random torques");
    let space = env.action_space().clone();
    let mut total = 0.0;
    for k in 0..CHECK_EPISODES {
        env.reset(Some(k)).unwrap();
        loop {
            let a = gait_env::ActionSpace::sample(&space, &NoMask, &mut rng);
            let s = env.step(a).unwrap();
            total += f64::from(s.reward.total());
            if s.done() {
                break;
            }
        }
    }
    total / CHECK_EPISODES as f64
}

#[test]
fn the_pendulum_passes_check_env_and_cem_learns_its_box_actions_through_the_runner() {
    check_env(&mut pendulum_v1(), 11, 300).unwrap();
    let (_root, dir) = fresh("learn");
    // Random torques score about -1 200; CEM's small network, measured with
    // `cargo run --release -p gait-learn --example cem_pendulum`, about -550.
    let mut level = SwingUp {
        goal_return: -750.0,
    };
    let (kept, steps, _) = run_level(&mut level, &plan(), &dir, None, &Quiet)
        .unwrap()
        .into_result();
    let random = random_return();
    let kept = kept.expect("better than -750 within the budget");
    assert!(steps >= 1_600_000, "{steps} steps");
    assert!(random < -1000.0, "random torques scored {random}");
    // The kept policy is a box policy on disk, as good on other episodes.
    let mut policy = BoxPolicy::load(&dir.join("policy.safetensors")).unwrap();
    let other = level.check(&mut policy, &mut pendulum_v1(), 100).unwrap();
    assert!(
        other.outcome > random + 300.0,
        "kept {kept}, on other episodes {}, random {random}",
        other.outcome
    );
}

#[test]
fn a_stopped_box_run_resumes_to_the_same_policy() {
    let ((_a, straight), (_b, stopped)) = (fresh("straight"), fresh("stopped"));
    let mut level = SwingUp {
        goal_return: -750.0,
    };
    let plan = LevelPlan {
        learner: plan().learner.with_total_steps(400_000),
        check_every_steps: 100_000,
        ..plan()
    };
    let expected = run_level(&mut level, &plan, &straight, None, &Quiet)
        .unwrap()
        .into_result();
    let stop = AtomicBool::new(false);
    let stopper = StopAfter {
        after: 150_000,
        seen: AtomicU64::new(0),
        stop: &stop,
    };
    let err = run_level(&mut level, &plan, &stopped, Some(&stop), &stopper)
        .err()
        .expect("stopped");
    assert!(format!("{err:#}").contains("interrupted"), "{err:#}");
    let resumed = run_level(&mut level, &plan, &stopped, None, &Quiet).unwrap();
    assert!(matches!(resumed, LevelRun::Learned(_)));
    assert_eq!(resumed.into_result(), expected);
    assert_eq!(
        std::fs::read(straight.join("policy.safetensors")).unwrap(),
        std::fs::read(stopped.join("policy.safetensors")).unwrap(),
        "the kept policy is the same network"
    );
}

#[test]
fn a_discrete_level_refuses_a_box_learner_by_name() {
    let mut env = gait_env::classic::cartpole_v1();
    let err = gait_learn::open_learner(
        &LearnerConfig::Cem(CemConfig::default()),
        1,
        &env,
        Path::new("/nonexistent"),
    )
    .err()
    .expect("refused");
    assert_eq!(
        err.to_string(),
        "learner cem cannot learn CartPole-v1: its action space is discrete"
    );
    env.reset(Some(0)).unwrap();
}
