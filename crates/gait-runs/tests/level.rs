//! The level runner over a toy level (CartPole): a run stopped and resumed keeps what
//! the run that never stopped keeps, including a success found before the stop.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use gait_env::classic::cartpole_v1;
use gait_env::{Env, TimeLimit};
use gait_learn::dqn::DqnConfig;
use gait_learn::{LearnerConfig, Policy};
use gait_runs::Result;
use gait_runs::level::{Check, Keep, Learned, Level, LevelPlan, LevelRun, Purpose, run_level};
use gait_runs::progress::{Progress, Quiet};

type CartPoleEnv = TimeLimit<gait_env::classic::CartPole>;

/// Balance the pole for `goal_steps` steps; a longer episode is a better one.
struct Balance {
    keep: Keep,
    goal_steps: usize,
}

impl Level for Balance {
    type Env = CartPoleEnv;
    type Outcome = usize;
    type Result = (Option<usize>, Option<u64>, u64, usize);

    fn seed_label(&self) -> &'static str {
        "balance"
    }
    fn result_file(&self) -> &'static str {
        "result.json"
    }
    fn policy_file(&self) -> &'static str {
        "policy.safetensors"
    }
    fn keep(&self) -> Keep {
        self.keep
    }
    fn describe(&self) -> String {
        "balance".into()
    }
    fn make_env(&self, _purpose: Purpose) -> Result<CartPoleEnv> {
        Ok(cartpole_v1())
    }
    fn check(
        &mut self,
        policy: &mut dyn Policy,
        env: &mut CartPoleEnv,
        seed: u64,
    ) -> Result<Check<usize>> {
        let mut obs = env.reset(Some(seed))?;
        let mut steps = 0;
        loop {
            let step = env.step(policy.act(&obs, &env.action_mask()))?;
            steps += 1;
            if step.done() {
                return Ok(Check {
                    success: steps >= self.goal_steps,
                    rejected: false,
                    score: -(steps as f64),
                    outcome: steps,
                });
            }
            obs = step.observation;
        }
    }
    fn gait(
        _dir: &Path,
        _robot: &gait_robot::RobotModel,
    ) -> Result<Box<dyn gait_runs::eval::Gait>> {
        Err(gait_runs::RunError::Internal {
            what: "a balanced pole is no gait",
        })
    }
    fn result(&self, learned: Learned<usize>) -> Self::Result {
        (
            learned.kept.map(|k| k.outcome),
            learned.steps_to_first_success,
            learned.steps,
            learned.last.outcome,
        )
    }
}

fn config() -> DqnConfig {
    let mut c = DqnConfig::tuned();
    c.buffer_capacity = 2_000;
    c.batch_size = 32;
    c.learning_starts = 200;
    c.epsilon.decay_steps = 1_500;
    c.q_network.hidden_units = vec![32, 32];
    c.total_steps = 3_000;
    c.log_interval = 100;
    c
}

fn plan(config: &DqnConfig) -> LevelPlan {
    LevelPlan {
        learner: LearnerConfig::Dqn(config.clone()),
        check_every_steps: 100,
        restart_every_steps: 0,
        seed: 5,
    }
}

/// A path with nothing there, inside a fresh folder that is removed when dropped.
fn fresh(name: &str) -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::Builder::new()
        .prefix(&format!("gait-runs-level-{name}-"))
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

fn run(
    level: &mut Balance,
    dir: &Path,
    stop: Option<&AtomicBool>,
    p: &dyn Progress,
) -> Result<LevelRun<<Balance as Level>::Result>> {
    run_level(level, &plan(&config()), dir, stop, p)
}

#[test]
fn a_best_kept_before_a_stop_survives_the_resume() {
    let ((_a, straight), (_b, stopped)) = (fresh("straight"), fresh("stopped"));
    let mut level = Balance {
        keep: Keep::Best,
        goal_steps: 30,
    };
    let expected = run(&mut level, &straight, None, &Quiet)
        .unwrap()
        .into_result();
    let first = expected
        .1
        .expect("the toy level is learned within the budget");
    assert!(first < 2_500, "first success at {first}");

    // Stopped in the middle of the chunk after the first success.
    let stop = AtomicBool::new(false);
    let stopper = StopAfter {
        after: first + 50,
        seen: AtomicU64::new(0),
        stop: &stop,
    };
    let err = run(&mut level, &stopped, Some(&stop), &stopper)
        .err()
        .expect("stopped");
    assert!(format!("{err:#}").contains("interrupted"), "{err:#}");
    let resumed = run(&mut level, &stopped, None, &Quiet).unwrap();
    assert!(matches!(resumed, LevelRun::Learned(_)));
    assert_eq!(resumed.into_result(), expected);
    assert_eq!(
        std::fs::read(straight.join("policy.safetensors")).unwrap(),
        std::fs::read(stopped.join("policy.safetensors")).unwrap(),
        "the kept policy is the same network"
    );
    // A finished run is read back.
    assert!(matches!(
        run(&mut level, &stopped, None, &Quiet).unwrap(),
        LevelRun::ReadBack(r) if r == expected
    ));
}

#[test]
fn keep_first_stops_at_the_first_success() {
    let (_root, dir) = fresh("first");
    let mut level = Balance {
        keep: Keep::First,
        goal_steps: 30,
    };
    let (kept, first, steps, last) = run(&mut level, &dir, None, &Quiet).unwrap().into_result();
    assert_eq!(first, Some(steps), "learning stops at the first success");
    assert_eq!(kept, Some(last));
    assert!(last >= 30);
}

/// [`Balance`] whose checks also step a simulated world, one physics step a balanced
/// step, so that the runner has physics steps to count.
struct Counted {
    inner: Balance,
    world: gait_sim::World,
}

impl Level for Counted {
    type Env = CartPoleEnv;
    type Outcome = usize;
    type Result = (gait_runs::level::PhysicsSteps, f64);

    fn seed_label(&self) -> &'static str {
        self.inner.seed_label()
    }
    fn result_file(&self) -> &'static str {
        self.inner.result_file()
    }
    fn policy_file(&self) -> &'static str {
        self.inner.policy_file()
    }
    fn keep(&self) -> Keep {
        self.inner.keep()
    }
    fn describe(&self) -> String {
        self.inner.describe()
    }
    fn make_env(&self, purpose: Purpose) -> Result<CartPoleEnv> {
        self.inner.make_env(purpose)
    }
    fn check(
        &mut self,
        policy: &mut dyn Policy,
        env: &mut CartPoleEnv,
        seed: u64,
    ) -> Result<Check<usize>> {
        let check = self.inner.check(policy, env, seed)?;
        for _ in 0..check.outcome {
            self.world.step()?;
        }
        Ok(check)
    }
    fn gait(dir: &Path, robot: &gait_robot::RobotModel) -> Result<Box<dyn gait_runs::eval::Gait>> {
        Balance::gait(dir, robot)
    }
    fn result(&self, learned: Learned<usize>) -> Self::Result {
        (learned.physics, learned.wall_s)
    }
}

#[test]
fn a_resumed_run_counts_the_physics_steps_and_wall_time_of_the_whole_run() {
    let robot = gait_robot::RobotModel::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"),
    )
    .unwrap();
    let level = || Counted {
        inner: Balance {
            keep: Keep::Best,
            goal_steps: 30,
        },
        world: gait_sim::World::new(&robot, gait_sim::SimConfig::default()).unwrap(),
    };
    let ((_a, straight), (_b, stopped)) = (fresh("counted"), fresh("counted-stopped"));
    let (physics, _) = run_level(&mut level(), &plan(&config()), &straight, None, &Quiet)
        .unwrap()
        .into_result();
    assert!(physics.checks > 0, "{physics:?}");

    let stop = AtomicBool::new(false);
    let stopper = StopAfter {
        after: 1_500,
        seen: AtomicU64::new(0),
        stop: &stop,
    };
    let plan = plan(&config());
    run_level(&mut level(), &plan, &stopped, Some(&stop), &stopper)
        .err()
        .expect("stopped");
    let state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(stopped.join("level_state.json")).unwrap())
            .unwrap();
    let spent_s = state["wall_s"].as_f64().unwrap();
    // The resumed run counts what the stopped one simulated and spent too.
    let (resumed, wall_s) = run_level(&mut level(), &plan, &stopped, None, &Quiet)
        .unwrap()
        .into_result();
    assert_eq!(resumed, physics);
    assert!(spent_s > 0.0 && wall_s > spent_s, "{spent_s} then {wall_s}");
    // A run read back counts its whole run as well.
    let (read_back, physics_of) = gait_runs::level::tally(
        &[run_level(&mut level(), &plan, &stopped, None, &Quiet).unwrap()],
        |r| r.0,
    );
    assert_eq!((read_back, physics_of), (1, physics));
}
