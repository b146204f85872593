//! The `goto` environment: one action per activity, each run by its walker for an
//! option's time, over the marker the episode draws.

use gait_env::{ActionMask, BoxSpace, Discrete, Env, EnvError, EnvId, Reward, Step};
use gait_sim::{Odometry, World};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::{GOTO_OBSERVATION_SIZE, GotoConfig};
use crate::error::{TaskError, invalid};
use crate::{Activity, FallDetection, Walker, wrap_rad};

/// How often the task reads the sensors for odometry inside an option, seconds: as
/// an activity's training episode reads them within an action, so that a walker
/// that observes its drift ([`Walker::between_ticks`]) reads it here as it learned to.
const ODOMETRY_EVERY_S: f64 = crate::CHECK_EVERY_S;

/// What a `goto` step tells beside the observation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GotoInfo {
    /// The activity the step ran.
    pub activity: Activity,
    /// The marker's distance by the robot's own account, metres.
    pub distance_m: f64,
    /// The heading error by the inertial unit, degrees (target less heading).
    pub heading_error_deg: f64,
    /// The marker's distance by ground truth (the feet's midpoint), metres.
    pub truth_distance_m: f64,
    /// The heading error by ground truth, degrees.
    pub truth_heading_error_deg: f64,
    /// Simulated time since the episode began, seconds.
    pub time_s: f64,
    /// Whether the robot fell (the fall detection's verdict).
    pub fell: bool,
    /// Whether the robot believes it reached the marker.
    pub reached: bool,
}

/// A marker and the heading to face there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Where it is from the start's feet midpoint, along the start's axes, metres.
    pub xy_m: [f64; 2],
    /// The heading to face, radians from the start's.
    pub heading_rad: f64,
}

impl Marker {
    /// The marker of an episode seeded `seed`.
    pub fn draw(config: &GotoConfig, seed: u64) -> Marker {
        let mut rng = gait_env::derive_rng(seed, "marker");
        let mut uniform = |[a, b]: [f64; 2]| {
            if b > a { rng.random_range(a..=b) } else { a }
        };
        let d = uniform(config.marker_distance_m);
        let bearing = uniform(config.marker_bearing_deg).to_radians();
        let heading = uniform(config.goal_heading_deg).to_radians();
        Marker {
            xy_m: [d * bearing.cos(), d * bearing.sin()],
            heading_rad: heading,
        }
    }
}

/// The level-3 environment: one action per activity, 4 observed values (the marker
/// ahead and to the left in the robot's frame, metres; the sine and cosine of the
/// heading error), reward terms `goal`, `fall`, `time`, `progress`.
///
/// Version history: v1, the first.
pub struct GotoEnv {
    id: EnvId,
    world: World,
    config: GotoConfig,
    walkers: Vec<Box<dyn Walker>>,
    fall: FallDetection,
    space: BoxSpace,
    actions: Discrete,
    start_perturbation_deg: f64,
    odometry: Odometry,
    marker: Marker,
    /// The marker in the world (ground truth), metres.
    marker_world: [f64; 2],
    start_yaw_truth: f64,
    start_time: f64,
    potential: f64,
    running: bool,
    next_seed: u64,
    /// The action of the episode's last step, if it has stepped.
    last_action: Option<usize>,
    /// How long the last action's activity has run since it began, seconds.
    run_s: f64,
}

impl GotoEnv {
    /// The task on `world` with the activities' walkers (in action order).
    pub fn new(
        world: World,
        walkers: Vec<Box<dyn Walker>>,
        config: GotoConfig,
        fall: FallDetection,
        start_perturbation_deg: f64,
    ) -> Result<GotoEnv, TaskError> {
        config.validate()?;
        if walkers.len() != config.activities.len() {
            return Err(invalid(
                "goto.activities",
                config.activities.len(),
                format!(
                    "names as many activities as walkers are given ({})",
                    walkers.len()
                ),
            ));
        }
        for w in &walkers {
            world
                .config()
                .steps_per(w.control_dt_s(), "an activity's action time")?;
        }
        let far = (config.marker_distance_m[1] + 3.0) as f32;
        let space = BoxSpace::new(vec![-far, -far, -1.0, -1.0], vec![far, far, 1.0, 1.0]);
        debug_assert_eq!(space.low.len(), GOTO_OBSERVATION_SIZE);
        let odometry = Odometry::about(config.odometry);
        Ok(GotoEnv {
            id: EnvId::new("NaoGoto", 1),
            world,
            config,
            actions: Discrete::new(walkers.len()),
            walkers,
            fall,
            space,
            start_perturbation_deg,
            odometry,
            marker: Marker {
                xy_m: [0.0; 2],
                heading_rad: 0.0,
            },
            marker_world: [0.0; 2],
            start_yaw_truth: 0.0,
            start_time: 0.0,
            potential: 0.0,
            running: false,
            next_seed: 0,
            last_action: None,
            run_s: 0.0,
        })
    }

    /// The simulated world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// This episode's marker.
    pub fn marker(&self) -> Marker {
        self.marker
    }

    /// The marker in the world frame (ground truth), metres, and the heading to face
    /// there, radians.
    pub fn marker_world(&self) -> ([f64; 2], f64) {
        (
            self.marker_world,
            self.start_yaw_truth + self.marker.heading_rad,
        )
    }

    /// Where the marker is by the robot's estimate, `[ahead, left]` in its frame,
    /// metres, and the heading error, radians.
    fn estimate(&self, yaw: f64) -> ([f64; 2], f64) {
        let p = self.odometry.feet_moved_m();
        let d = [self.marker.xy_m[0] - p[0], self.marker.xy_m[1] - p[1]];
        let (s, c) = yaw.sin_cos();
        (
            [c * d[0] + s * d[1], -s * d[0] + c * d[1]],
            wrap_rad(self.marker.heading_rad - yaw),
        )
    }

    fn observe(&self, yaw: f64) -> Vec<f32> {
        let (rel, err) = self.estimate(yaw);
        let far = self.space.high[0];
        vec![
            (rel[0] as f32).clamp(-far, far),
            (rel[1] as f32).clamp(-far, far),
            err.sin() as f32,
            err.cos() as f32,
        ]
    }

    fn potential_of(&self, yaw: f64) -> f64 {
        let (rel, err) = self.estimate(yaw);
        -(f64::from(self.config.progress_per_m) * rel[0].hypot(rel[1])
            + f64::from(self.config.progress_per_rad) * err.abs())
    }

    /// Ground truth: the marker's distance from the feet's midpoint, and the heading
    /// error, radians.
    fn truth(&self) -> (f64, f64) {
        let t = self.world.ground_truth();
        let mid = t.feet_midpoint();
        let (goal, heading) = self.marker_world();
        (
            (goal[0] - mid[0]).hypot(goal[1] - mid[1]),
            wrap_rad(heading - t.yaw),
        )
    }

    /// Holds the start posture of `action`'s activity for `seconds` (the world's
    /// odometry read as in an option); whether the robot fell meanwhile.
    fn settle(
        &mut self,
        action: usize,
        seconds: f64,
        on_frame: &mut dyn FnMut(&World, f64),
    ) -> Result<bool, gait_sim::SimError> {
        let posture = self.walkers[action]
            .start_posture()
            .unwrap_or(self.world.robot().stand_init);
        self.world.set_targets_clamped(&posture);
        let chunk = self.world.config().steps_near(ODOMETRY_EVERY_S);
        let chunks = (seconds / ODOMETRY_EVERY_S).round().max(1.0) as usize;
        for _ in 0..chunks {
            let s = self.world.sense();
            self.odometry.update(&mut self.world, &s);
            self.world.step_n(chunk)?;
            on_frame(&self.world, self.world.time() - self.start_time);
            let s = self.world.sense();
            if self.fall.fallen(&s, self.world.ground_truth().fell) {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// [`Env::step`], with `on_frame` seeing the world every physics chunk (a replay
    /// records it) at its time since the episode began.
    pub fn step_observed(
        &mut self,
        action: usize,
        on_frame: &mut dyn FnMut(&World, f64),
    ) -> std::result::Result<Step<GotoInfo>, EnvError> {
        if !self.running {
            return Err(EnvError::NeedsReset {
                id: self.id.clone(),
            });
        }
        if action >= self.walkers.len() {
            return Err(EnvError::ActionOutOfRange {
                action,
                n_actions: self.walkers.len(),
            });
        }
        let backend = |id: &EnvId, e: String| EnvError::Backend {
            id: id.clone(),
            message: e,
        };
        let switched = self.last_action.is_some_and(|last| last != action);
        let c = &self.config;
        let run_long =
            !switched && c.resettle_after_s > 0.0 && self.run_s >= c.resettle_after_s - 1e-9;
        self.last_action = Some(action);
        let settled_s = if (switched || run_long) && c.settle_s > 0.0 {
            c.settle_s
        } else {
            0.0
        };
        if switched || settled_s > 0.0 {
            self.run_s = 0.0;
        }
        let mut fell = settled_s > 0.0
            && self
                .settle(action, settled_s, on_frame)
                .map_err(|e| backend(&self.id, e.to_string()))?;
        let s = self.world.sense();
        let walker = &mut self.walkers[action];
        walker.set_heading_offset(s.imu.yaw);
        walker
            .start(&mut self.world)
            .map_err(|e| backend(&self.id, e.to_string()))?;
        let dt = walker.control_dt_s();
        let steps = self.world.config().steps_near(dt);
        let chunk = self.world.config().steps_near(ODOMETRY_EVERY_S).min(steps);
        let ticks = if fell {
            0
        } else {
            (self.config.option_s / dt).round().max(1.0) as usize
        };
        self.run_s += ticks as f64 * dt;
        'option: for _ in 0..ticks {
            let s = self.world.sense();
            self.odometry.update(&mut self.world, &s);
            walker
                .tick(&mut self.world, &s)
                .map_err(|e| backend(&self.id, e.to_string()))?;
            let mut done = 0;
            while done < steps {
                let n = chunk.min(steps - done);
                self.world
                    .step_n(n)
                    .map_err(|e| backend(&self.id, e.to_string()))?;
                done += n;
                on_frame(&self.world, self.world.time() - self.start_time);
                if done < steps {
                    let s = self.world.sense();
                    self.odometry.update(&mut self.world, &s);
                    walker
                        .between_ticks(&mut self.world, &s)
                        .map_err(|e| backend(&self.id, e.to_string()))?;
                }
            }
            let s = self.world.sense();
            if self.fall.fallen(&s, self.world.ground_truth().fell) {
                fell = true;
                break 'option;
            }
        }
        let s = self.world.sense();
        self.odometry.update(&mut self.world, &s);
        let yaw = s.imu.yaw;
        let (rel, err) = self.estimate(yaw);
        let distance = rel[0].hypot(rel[1]);
        let reached = !fell
            && distance <= self.config.reach_m - self.config.stop_margin_m
            && err.abs().to_degrees()
                <= self.config.heading_tolerance_deg - self.config.stop_margin_deg;
        let time_s = self.world.time() - self.start_time;
        let truncated = !fell && !reached && time_s >= self.config.max_episode_s - 1e-9;
        let potential = self.potential_of(yaw);
        let c = &self.config;
        let reward = Reward::new()
            .with("goal", if reached { c.reward_goal } else { 0.0 })
            .with("fall", if fell { c.reward_fall } else { 0.0 })
            .with("time", c.reward_per_s * (c.option_s + settled_s) as f32)
            .with("progress", (potential - self.potential) as f32);
        self.potential = potential;
        let (truth_distance_m, truth_err) = self.truth();
        let terminated = fell || reached;
        self.running = !(terminated || truncated);
        Ok(Step {
            observation: self.observe(yaw),
            reward,
            terminated,
            truncated,
            info: GotoInfo {
                activity: c.activities[action],
                distance_m: distance,
                heading_error_deg: err.to_degrees(),
                truth_distance_m,
                truth_heading_error_deg: truth_err.to_degrees(),
                time_s,
                fell,
                reached,
            },
        })
    }
}

impl Env for GotoEnv {
    type Info = GotoInfo;

    fn id(&self) -> &EnvId {
        &self.id
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }

    type Space = Discrete;

    fn action_space(&self) -> &Discrete {
        &self.actions
    }

    fn action_mask(&self) -> ActionMask {
        ActionMask::all(self.walkers.len())
    }

    fn reset(&mut self, seed: Option<u64>) -> std::result::Result<Vec<f32>, EnvError> {
        let seed = seed.unwrap_or(self.next_seed);
        self.next_seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        self.world.reset_with_seed(seed);
        if self.start_perturbation_deg > 0.0 {
            let stream = gait_env::derive_seed(seed, "start perturbation");
            self.world
                .hold_perturbed_stand(self.start_perturbation_deg, stream, crate::START_SETTLE_S)
                .map_err(|e| EnvError::Backend {
                    id: self.id.clone(),
                    message: e.to_string(),
                })?;
        }
        self.marker = Marker::draw(&self.config, seed);
        let t = self.world.ground_truth();
        let mid = t.feet_midpoint();
        let m = self.marker.xy_m;
        self.marker_world = [mid[0] + m[0], mid[1] + m[1]];
        self.start_yaw_truth = t.yaw;
        self.start_time = self.world.time();
        self.odometry = Odometry::about(self.config.odometry);
        let s = self.world.sense();
        self.odometry.update(&mut self.world, &s);
        self.potential = self.potential_of(s.imu.yaw);
        self.running = true;
        self.last_action = None;
        self.run_s = 0.0;
        Ok(self.observe(s.imu.yaw))
    }

    fn step(&mut self, action: usize) -> std::result::Result<Step<GotoInfo>, EnvError> {
        self.step_observed(action, &mut |_, _| {})
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};

    use gait_robot::{Joints, RobotModel};
    use gait_sim::{Sensors, SimConfig};

    use super::*;
    use crate::WalkerError;
    use crate::activity::{TURN_LEFT, WALK_FORWARD};

    /// A walker that holds StandInit and counts its ticks: the task acts through any
    /// [`Walker`], a learned one or not.
    struct Stand {
        ticks: Arc<AtomicUsize>,
    }

    impl Walker for Stand {
        fn control_dt_s(&self) -> f64 {
            0.1
        }
        fn start_posture(&self) -> Option<Joints<f64>> {
            None
        }
        fn set_heading_offset(&mut self, _: f64) {}
        fn start(&mut self, world: &mut World) -> Result<(), WalkerError> {
            let stand = world.robot().stand_init;
            world.set_targets_clamped(&stand);
            Ok(())
        }
        fn tick(&mut self, _: &mut World, _: &Sensors) -> Result<(), WalkerError> {
            self.ticks.fetch_add(1, Ordering::Relaxed);
            Ok(())
        }
        fn between_ticks(&mut self, _: &mut World, _: &Sensors) -> Result<(), WalkerError> {
            Ok(())
        }
    }

    fn env(walkers: usize, ticks: &Arc<AtomicUsize>) -> Result<GotoEnv, TaskError> {
        let robot = RobotModel::load(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"),
        )
        .unwrap();
        let world = World::new(&robot, SimConfig::default()).unwrap();
        let config = GotoConfig {
            activities: vec![WALK_FORWARD, TURN_LEFT],
            option_s: 0.2,
            ..GotoConfig::default()
        };
        let walkers = (0..walkers)
            .map(|_| {
                Box::new(Stand {
                    ticks: Arc::clone(ticks),
                }) as Box<dyn Walker>
            })
            .collect();
        GotoEnv::new(world, walkers, config, FallDetection::GroundTruth, 0.0)
    }

    #[test]
    fn an_action_runs_its_walker_for_an_option_and_the_env_passes_check_env() {
        let ticks = Arc::new(AtomicUsize::new(0));
        let mut e = env(2, &ticks).unwrap();
        e.reset(Some(3)).unwrap();
        let step = e.step(1).unwrap();
        assert_eq!(ticks.load(Ordering::Relaxed), 2, "0.2 s at 0.1 s a tick");
        assert_eq!(step.info.activity, TURN_LEFT);
        assert!(!step.done() && !step.info.fell, "{:?}", step.info);
        assert!((step.info.time_s - 0.2).abs() < 1e-9, "{:?}", step.info);
        let time = step.reward.term("time").unwrap();
        assert!((time + 0.02).abs() < 1e-6, "{time}");
        assert!(e.step(2).is_err(), "two actions, one a walker");
        gait_env::check_env(&mut e, 0, 3).unwrap();
    }

    #[test]
    fn a_walker_short_of_the_activities_is_refused() {
        let err = env(1, &Arc::new(AtomicUsize::new(0)))
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("goto.activities") && err.contains("walkers are given (1)"),
            "{err}"
        );
    }
}
