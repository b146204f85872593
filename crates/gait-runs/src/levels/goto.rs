//! Level 3: `goto`, a task learned from activities (the paper's third level: "tasks"
//! as sequences of activities).
//!
//! A marker is placed at a random distance and bearing from where the robot stands,
//! with a heading to face. Each action of the level-3 Q-network runs one learned
//! activity (walk forward, walk backward, turn left or right, step sideways) for
//! [`GotoConfig::option_s`] seconds: the activity's walker reads the sensors and picks
//! its poses, as it learned to, from a heading it takes for its own start. An action
//! that changes the activity first holds its start posture (StandInit for the walks,
//! turns and side steps) for [`GotoConfig::settle_s`], so
//! that the next activity begins near where it learned to begin; so does an action
//! that goes on with an activity that has run [`GotoConfig::resettle_after_s`]. The state
//! is where the marker is relative to the robot by the robot's own account (odometry
//! of the feet and the inertial unit's yaw) and how far its heading is from the one
//! to face. The episode ends when the robot believes it stands within
//! [`GotoConfig::reach_m`] of the marker, facing within
//! [`GotoConfig::heading_tolerance_deg`] (each less a margin for the estimate's
//! error, [`GotoConfig::stop_margin_m`] and [`GotoConfig::stop_margin_deg`]), on a
//! fall, or at the time limit.
//!
//! Rewards: `goal` (+10), `fall` (-10), `time` (a small cost a second), and a
//! potential-based `progress` term (Ng, Harada and Russell 1999) that pays each
//! metre and radian the robot's estimate comes closer, so that a random marker
//! 0.5-2 m away is not a needle in a haystack.

use std::path::{Path, PathBuf};

use gait_env::{ActionMask, BoxSpace, Discrete, Env, EnvError, EnvId, Reward, Step};
use gait_learn::Policy;
use gait_learn::dqn::GreedyPolicy;
use gait_robot::RobotModel;
use gait_sim::{Odometry, SimConfig, StancePoint, World};
use gait_tasks::{Activity, FallDetection, wrap_rad};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::eval::replay::Replay;
use crate::eval::trials::Gait;
use crate::levels::activity::{WALKER_DIR, load_activity};
use crate::levels::walk::WalkerGait;
use crate::runner::error::{Result, ResultExt, RunError, io, parse};
use crate::runner::fall::FallChoice;
use crate::runner::level::{Check, Keep, Learned, Level, PhysicsSteps, Purpose};
use crate::runner::preset::{LevelTable, Preset};

/// How often the task reads the sensors for odometry inside an option, seconds: as
/// an activity's training episode reads them within an action, so that a walker
/// that observes its drift (`Gait::between_ticks`) reads it here as it learned to.
const ODOMETRY_EVERY_S: f64 = gait_tasks::CHECK_EVERY_S;

/// Settings of the `goto` task (the preset's `[goto]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GotoConfig {
    /// The activities the task acts with, in action order (each a folder of
    /// `--activities DIR`). Default the six that move ([`Activity::MOVES`]: the walks and the turns).
    pub activities: Vec<Activity>,
    /// How long one action runs its activity, seconds. Default 1.2.
    pub option_s: f64,
    /// Before an action whose activity is not the last action's, the robot holds the
    /// next activity's start posture (StandInit for the walks, turns and side steps)
    /// this many seconds, so that each activity begins near where it learned to
    /// begin rather than in the middle of another's stride. The hold counts in the
    /// action's time. Default 0 (no hold: the next activity takes over at once).
    #[serde(skip_serializing_if = "is_zero")]
    pub settle_s: f64,
    /// Before an action whose activity is the last action's too, and which has run
    /// this many seconds since it began (at the episode's start or after a hold), the
    /// robot holds its start posture `settle_s` again: an activity learned to go its
    /// own course from standing (a side step 0.3 m in some 3 s, a turn 90° in some 3 s)
    /// and is not run on far past it. Default 0 (never: an activity goes on as long as
    /// the task chooses it). Needs `settle_s` above 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub resettle_after_s: f64,
    /// The marker's distance from the start, metres, drawn uniformly. Default
    /// [0.5, 2.0].
    pub marker_distance_m: [f64; 2],
    /// The marker's bearing from the start's heading, degrees (left positive), drawn
    /// uniformly. Default [-180, 180].
    pub marker_bearing_deg: [f64; 2],
    /// The heading to face at the marker, degrees from the start's, drawn uniformly.
    /// Default [-180, 180].
    pub goal_heading_deg: [f64; 2],
    /// How near the marker the robot must stop, metres. Default 0.10.
    pub reach_m: f64,
    /// How near the heading to face it must be, degrees. Default 15.
    pub heading_tolerance_deg: f64,
    /// The robot stops once its estimate is within `reach_m` less this many metres of
    /// the marker: a margin for its odometry's error, so that it stops inside the
    /// reach in truth too. Default 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub stop_margin_m: f64,
    /// As `stop_margin_m`, for the heading, degrees. Default 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub stop_margin_deg: f64,
    /// Simulated time before the episode is truncated, seconds. Default 60.
    pub max_episode_s: f64,
    /// Reward of reaching the marker (terminal). Default +10.
    pub reward_goal: f32,
    /// Reward of a fall (terminal). Default -10.
    pub reward_fall: f32,
    /// Reward per second (a cost of time). Default -0.1.
    pub reward_per_s: f32,
    /// Weight of the `progress` term per metre the estimated distance to the marker
    /// shrinks. Default 5.
    pub progress_per_m: f32,
    /// Weight of the `progress` term per radian the heading error shrinks. Default 1.
    pub progress_per_rad: f32,
    /// Environment steps (actions) of the learning. Default 6000.
    pub total_steps: u64,
    /// Steps between greedy checks. Default 500.
    pub eval_every_steps: u64,
    /// Markers a greedy check tries; the check keeps the policy that reaches the
    /// most. Default 8.
    pub check_markers: usize,
    /// Each training episode starts from StandInit perturbed by up to this many
    /// degrees a joint. Default 2.
    pub train_start_perturbation_deg: f64,
    /// The point of the stance foot the task's odometry takes to stand still
    /// ([`StancePoint`]): `"ankle"` (the default, what a run written before the choice
    /// used) or `"pressure"`, the centre of pressure of the foot's force sensors, about
    /// which a foot that twists in a turn or rolls onto its edge in a side step turns.
    #[serde(skip_serializing_if = "StancePoint::is_ankle")]
    pub odometry: StancePoint,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Default for GotoConfig {
    fn default() -> Self {
        GotoConfig {
            activities: Activity::MOVES.to_vec(),
            option_s: 1.2,
            settle_s: 0.0,
            resettle_after_s: 0.0,
            marker_distance_m: [0.5, 2.0],
            marker_bearing_deg: [-180.0, 180.0],
            goal_heading_deg: [-180.0, 180.0],
            reach_m: 0.10,
            heading_tolerance_deg: 15.0,
            stop_margin_m: 0.0,
            stop_margin_deg: 0.0,
            max_episode_s: 60.0,
            reward_goal: 10.0,
            reward_fall: -10.0,
            reward_per_s: -0.1,
            progress_per_m: 5.0,
            progress_per_rad: 1.0,
            total_steps: 6000,
            eval_every_steps: 500,
            check_markers: 8,
            train_start_perturbation_deg: 2.0,
            odometry: StancePoint::Ankle,
        }
    }
}

impl LevelTable for GotoConfig {
    const NAME: &'static str = "goto";
    const OPTIONAL: bool = false;
    /// Its own fields ([`GotoConfig::validate`]) and its learner with its budget
    /// ([`GotoConfig::learner`]).
    fn check(&self, preset: &Preset) -> Result<()> {
        self.validate()?;
        self.learner(preset)
            .validate()
            .with_context(|| format!("goto.total_steps = {}", self.total_steps))?;
        Ok(())
    }
}

impl GotoConfig {
    /// The task's learner: the preset's `[walk_dqn]` with `goto.total_steps`.
    pub fn learner(&self, preset: &Preset) -> gait_learn::LearnerConfig {
        preset.walk_learner().with_total_steps(self.total_steps)
    }

    /// Checks every setting; the error names the field (`goto.option_s`) and value.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, value: String, rule: &str| {
            Err(RunError::invalid(
                format!("goto.{field}"),
                value,
                rule.to_owned(),
            ))
        };
        if self.activities.is_empty() {
            return bad("activities", "[]".into(), "must name at least one activity");
        }
        if let Some(a) =
            (1..self.activities.len()).find(|&k| self.activities[..k].contains(&self.activities[k]))
        {
            return bad(
                "activities",
                self.activities[a].to_string(),
                "is named twice",
            );
        }
        if !(self.option_s > 0.0 && self.option_s <= 10.0) {
            return bad(
                "option_s",
                self.option_s.to_string(),
                "must be in (0, 10] s",
            );
        }
        if !(0.0..=5.0).contains(&self.settle_s) {
            return bad("settle_s", self.settle_s.to_string(), "must be in [0, 5] s");
        }
        if !(0.0..=60.0).contains(&self.resettle_after_s) {
            return bad(
                "resettle_after_s",
                self.resettle_after_s.to_string(),
                "must be in [0, 60] s",
            );
        }
        if self.resettle_after_s > 0.0 && self.settle_s == 0.0 {
            return bad(
                "resettle_after_s",
                self.resettle_after_s.to_string(),
                "needs a hold to make (goto.settle_s above 0)",
            );
        }
        let [near, far] = self.marker_distance_m;
        if !(near >= 0.0 && near <= far && far <= 20.0) {
            return bad(
                "marker_distance_m",
                format!("{:?}", self.marker_distance_m),
                "must be [near, far] with 0 <= near <= far <= 20 m",
            );
        }
        for (field, [a, b]) in [
            ("marker_bearing_deg", self.marker_bearing_deg),
            ("goal_heading_deg", self.goal_heading_deg),
        ] {
            if !(a >= -180.0 && a <= b && b <= 180.0) {
                return bad(
                    field,
                    format!("{:?}", [a, b]),
                    "must be [low, high] within [-180, 180] degrees",
                );
            }
        }
        if !(self.reach_m > 0.0 && self.reach_m <= 1.0) {
            return bad("reach_m", self.reach_m.to_string(), "must be in (0, 1] m");
        }
        if !(self.stop_margin_m >= 0.0 && self.stop_margin_m < self.reach_m) {
            return bad(
                "stop_margin_m",
                self.stop_margin_m.to_string(),
                "must be in [0, reach_m)",
            );
        }
        if !(self.stop_margin_deg >= 0.0 && self.stop_margin_deg < self.heading_tolerance_deg) {
            return bad(
                "stop_margin_deg",
                self.stop_margin_deg.to_string(),
                "must be in [0, heading_tolerance_deg)",
            );
        }
        if !(self.heading_tolerance_deg > 0.0 && self.heading_tolerance_deg <= 180.0) {
            return bad(
                "heading_tolerance_deg",
                self.heading_tolerance_deg.to_string(),
                "must be in (0, 180] degrees",
            );
        }
        if !(self.max_episode_s >= self.option_s && self.max_episode_s <= 600.0) {
            return bad(
                "max_episode_s",
                self.max_episode_s.to_string(),
                "must be at least one option and at most 600 s",
            );
        }
        for (field, v) in [
            ("reward_goal", self.reward_goal),
            ("reward_fall", self.reward_fall),
            ("reward_per_s", self.reward_per_s),
            ("progress_per_m", self.progress_per_m),
            ("progress_per_rad", self.progress_per_rad),
        ] {
            if !(v.is_finite() && v.abs() <= 1000.0) {
                return bad(field, v.to_string(), "must be finite, within ±1000");
            }
        }
        if self.total_steps == 0 || self.eval_every_steps == 0 || self.check_markers == 0 {
            return bad(
                "total_steps/eval_every_steps/check_markers",
                format!(
                    "{}/{}/{}",
                    self.total_steps, self.eval_every_steps, self.check_markers
                ),
                "must each be at least 1",
            );
        }
        if !(0.0..=20.0).contains(&self.train_start_perturbation_deg) {
            return bad(
                "train_start_perturbation_deg",
                self.train_start_perturbation_deg.to_string(),
                "must be in [0, 20] degrees",
            );
        }
        Ok(())
    }
}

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
    walkers: Vec<WalkerGait>,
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
        walkers: Vec<WalkerGait>,
        config: GotoConfig,
        fall: FallDetection,
        start_perturbation_deg: f64,
    ) -> Result<GotoEnv> {
        config.validate()?;
        if walkers.len() != config.activities.len() {
            return Err(RunError::invalid(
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
    ) -> Result<bool> {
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
                .hold_perturbed_stand(
                    self.start_perturbation_deg,
                    stream,
                    gait_tasks::START_SETTLE_S,
                )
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

/// The activity folder of `dir` for `activity`: `DIR/NAME`.
pub fn activity_dir(dir: &Path, activity: Activity) -> PathBuf {
    dir.join(activity.name())
}

/// Loads the walkers of `config`'s activities from the folders of `dir`; a missing
/// one is named.
pub fn load_walkers(
    dir: &Path,
    config: &GotoConfig,
    robot: &RobotModel,
) -> Result<Vec<WalkerGait>> {
    config
        .activities
        .iter()
        .map(|&a| {
            let folder = activity_dir(dir, a);
            if !folder.join(WALKER_DIR).is_dir() {
                return Err(RunError::argument(
                    "--activities",
                    dir.display(),
                    format!(
                        "has no learned {a} in {} (`gaitlab activity learn {a} --out {}` writes it)",
                        folder.display(),
                        folder.display()
                    ),
                ));
            }
            load_activity(&folder, robot).with_context(|| format!("activity {a}"))
        })
        .collect()
}

/// The task of `config` on a new world of `robot` and `sim`, acting with the
/// activities learned in `activities`, its episodes' starts perturbed by up to
/// `perturb_deg` a joint.
pub fn goto_env(
    robot: &RobotModel,
    sim: &SimConfig,
    config: &GotoConfig,
    activities: &Path,
    fall: FallDetection,
    perturb_deg: f64,
) -> Result<GotoEnv> {
    let walkers = load_walkers(activities, config, robot)?;
    let world = World::new(robot, sim.clone())?;
    GotoEnv::new(world, walkers, config.clone(), fall, perturb_deg)
}

/// What a greedy check of the task keeps: markers reached of those tried.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GotoCheck {
    /// Markers reached (by the robot's own account).
    pub reached: usize,
    /// Markers tried.
    pub tried: usize,
    /// Falls.
    pub falls: usize,
    /// Mean time of the reached ones, seconds.
    pub mean_time_s: Option<f64>,
}

/// What `task learn goto` writes to `task_run.json` beside the network.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TaskFile {
    /// The task's settings.
    pub config: GotoConfig,
    /// The folder of activities it acts with.
    pub activities_dir: PathBuf,
    /// The kept greedy check, if any reached a marker.
    pub kept: Option<GotoCheck>,
    /// Environment steps until a check first reached a marker.
    pub iterations_to_converge: Option<u64>,
    /// Environment steps of the run.
    pub steps: u64,
    /// Wall time of the run, seconds.
    pub wall_s: f64,
    /// Physics steps of the run.
    pub physics: PhysicsSteps,
}

/// The size of the goto task's observation: the marker ahead and to the left by the
/// robot's estimate (metres), and the sine and cosine of the heading error.
pub const GOTO_OBSERVATION_SIZE: usize = 4;

/// The task file's name in its run directory.
pub const TASK_FILE: &str = "task_run.json";
/// The task's network.
pub const TASK_NET: &str = "task.safetensors";

/// `goto` as a [`Level`]: the policy that reaches the most of a check's markers kept.
pub struct GotoLevel<'a> {
    robot: &'a RobotModel,
    sim: &'a SimConfig,
    config: GotoConfig,
    activities: &'a Path,
    fall: &'a FallChoice,
}

impl<'a> GotoLevel<'a> {
    /// The `goto` of `config` in `preset`'s physics over the activities in
    /// `activities`.
    pub fn new(
        robot: &'a RobotModel,
        preset: &'a Preset,
        config: GotoConfig,
        activities: &'a Path,
        fall: &'a FallChoice,
    ) -> Self {
        GotoLevel {
            robot,
            sim: &preset.sim,
            config,
            activities,
            fall,
        }
    }
}

impl Level for GotoLevel<'_> {
    type Env = GotoEnv;
    type Outcome = GotoCheck;
    type Result = TaskFile;

    fn seed_label(&self) -> &'static str {
        "goto"
    }
    fn result_file(&self) -> &'static str {
        TASK_FILE
    }
    fn policy_file(&self) -> &'static str {
        TASK_NET
    }
    fn keep(&self) -> Keep {
        Keep::Best
    }
    fn describe(&self) -> String {
        "goto".into()
    }

    fn make_env(&self, purpose: Purpose) -> Result<GotoEnv> {
        let perturb = match purpose {
            Purpose::Train => self.config.train_start_perturbation_deg,
            Purpose::Check => 0.0,
        };
        goto_env(
            self.robot,
            self.sim,
            &self.config,
            self.activities,
            self.fall.detection(),
            perturb,
        )
    }

    fn check(
        &mut self,
        policy: &mut dyn Policy,
        env: &mut GotoEnv,
        seed: u64,
    ) -> Result<Check<GotoCheck>> {
        let tried = self.config.check_markers;
        let (mut reached, mut falls, mut times) = (0, 0, Vec::new());
        for k in 0..tried {
            let info = greedy_episode(
                policy,
                env,
                gait_learn::derive_seed_indexed(seed, "marker", k as u64),
                &mut |_, _| {},
            )?;
            falls += usize::from(info.fell);
            if info.reached {
                reached += 1;
                times.push(info.time_s);
            }
        }
        let mean_time_s =
            (!times.is_empty()).then(|| times.iter().sum::<f64>() / times.len() as f64);
        Ok(Check {
            success: reached > 0,
            rejected: false,
            // More markers first, then sooner.
            score: -(reached as f64) * 1e4 + mean_time_s.unwrap_or(0.0),
            outcome: GotoCheck {
                reached,
                tried,
                falls,
                mean_time_s,
            },
        })
    }

    fn result(&self, learned: Learned<GotoCheck>) -> TaskFile {
        TaskFile {
            config: self.config.clone(),
            activities_dir: self.activities.to_owned(),
            kept: learned.kept.map(|k| k.outcome),
            iterations_to_converge: learned.steps_to_first_success,
            steps: learned.steps,
            wall_s: learned.wall_s,
            physics: learned.physics,
        }
    }

    fn gait(_dir: &Path, _robot: &RobotModel) -> Result<Box<dyn Gait>> {
        Err(RunError::argument(
            "gait",
            "task:DIR",
            "a task is run by `gaitlab eval task:DIR` and `gaitlab view task:DIR`, which place its markers",
        ))
    }
}

/// One greedy episode of `policy` in `env` from `seed`; its last step's info and the
/// activities it ran.
pub fn greedy_episode(
    policy: &mut dyn Policy,
    env: &mut GotoEnv,
    seed: u64,
    on_frame: &mut dyn FnMut(&World, f64),
) -> Result<GotoInfo> {
    Ok(greedy_run(policy, env, seed, on_frame)?.0)
}

fn greedy_run(
    policy: &mut dyn Policy,
    env: &mut GotoEnv,
    seed: u64,
    on_frame: &mut dyn FnMut(&World, f64),
) -> Result<(GotoInfo, Vec<Activity>)> {
    let obs = env.reset(Some(seed))?;
    greedy_from(policy, env, obs, on_frame)
}

/// The rest of a greedy episode from its observation `obs` (the env just reset); its
/// last step's info and the activities it ran.
fn greedy_from(
    policy: &mut dyn Policy,
    env: &mut GotoEnv,
    mut obs: Vec<f32>,
    on_frame: &mut dyn FnMut(&World, f64),
) -> Result<(GotoInfo, Vec<Activity>)> {
    let mut ran = Vec::new();
    loop {
        let a = policy.act(&obs, &env.action_mask());
        let step = env.step_observed(a, on_frame)?;
        ran.push(step.info.activity);
        if step.done() {
            return Ok((step.info, ran));
        }
        obs = step.observation;
    }
}

/// A learned task, loaded: its settings, its policy, its walkers.
pub struct LearnedTask {
    /// What it was learned with.
    pub file: TaskFile,
    policy: GreedyPolicy,
    dir: PathBuf,
}

/// The sonars' wall a task run in `dir` learned with: its `config.toml`'s
/// `[sim] wall_distance_m`, metres (None if the file names none).
pub fn trained_wall_m(dir: &Path) -> Result<Option<f64>> {
    let file = dir.join("config.toml");
    let text = std::fs::read_to_string(&file).map_err(io("reading", &file))?;
    let invalid = |e| parse("invalid run configuration", &file)(e);
    let table: toml::Table = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
    match table.get("sim").and_then(|s| s.get("wall_distance_m")) {
        None => Ok(None),
        Some(v) => v.as_float().map(Some).ok_or_else(|| {
            invalid(format!(
                "sim.wall_distance_m = {v} is not a number of metres"
            ))
        }),
    }
}

impl LearnedTask {
    /// Loads the task `task learn` wrote to `dir`.
    pub fn load(dir: &Path) -> Result<LearnedTask> {
        let file = dir.join(TASK_DIR).join(TASK_FILE);
        if !file.is_file() {
            return Err(RunError::argument(
                "gait",
                format!("\"task:{}\"", dir.display()),
                format!(
                    "{} holds no learned task (no {TASK_DIR}/{TASK_FILE}); `gaitlab task learn goto` writes one",
                    dir.display()
                ),
            ));
        }
        let text = std::fs::read_to_string(&file).map_err(io("reading", &file))?;
        let task: TaskFile =
            serde_json::from_str(&text).map_err(parse("invalid task file", &file))?;
        // Read back as its settings were checked when it was learned, and against its
        // network: a network acts once per activity, on the task's observation.
        let invalid = |message: String| parse("invalid task file", &file)(message);
        task.config
            .validate()
            .map_err(|e| invalid(format!("config: {}", e.chain())))?;
        let net_file = dir.join(TASK_DIR).join(TASK_NET);
        let policy = GreedyPolicy::load(&net_file, None)?;
        let net = policy.q_network().config();
        let activities = &task.config.activities;
        if net.outputs() != activities.len() {
            return Err(invalid(format!(
                "config.activities = {:?}: its network {} has {} outputs, one an activity, not {}",
                activities.iter().map(|a| a.name()).collect::<Vec<_>>(),
                net_file.display(),
                net.outputs(),
                activities.len(),
            )));
        }
        if net.inputs != GOTO_OBSERVATION_SIZE {
            return Err(invalid(format!(
                "its network {} takes {} inputs, not the {GOTO_OBSERVATION_SIZE} values the task observes",
                net_file.display(),
                net.inputs,
            )));
        }
        Ok(LearnedTask {
            file: task,
            policy,
            dir: dir.to_owned(),
        })
    }

    /// Its environment on `sim` for `robot`, its start perturbed by up to
    /// `perturb_deg` a joint.
    pub fn env(
        &self,
        robot: &RobotModel,
        sim: &SimConfig,
        fall: FallDetection,
        perturb_deg: f64,
    ) -> Result<GotoEnv> {
        let f = &self.file;
        goto_env(robot, sim, &f.config, &f.activities_dir, fall, perturb_deg)
    }
}

/// One trial of a task, by ground truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskTrial {
    /// Trial number, from 0.
    pub trial: usize,
    /// Its seed (marker, perturbation, noise).
    pub seed: u64,
    /// The marker, from the start's feet midpoint along the start's axes, metres.
    pub marker_m: [f64; 2],
    /// The heading to face, degrees from the start's.
    pub goal_heading_deg: f64,
    /// The robot stopped within the reach of the marker facing within the tolerance,
    /// by ground truth, without a fall.
    pub success: bool,
    /// The robot believed it had reached the marker.
    pub reached_by_estimate: bool,
    /// Whether it fell.
    pub fell: bool,
    /// The episode's simulated time, seconds.
    pub time_s: f64,
    /// The marker's distance at the end, by ground truth, metres.
    pub final_distance_m: f64,
    /// The heading error at the end, by ground truth, degrees.
    pub final_heading_error_deg: f64,
    /// The activities it ran, in order.
    pub activities: Vec<Activity>,
}

/// The trials of a task, summarised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskSummary {
    /// Trials.
    pub trials: usize,
    /// Successes by ground truth.
    pub successes: usize,
    /// Trials whose robot believed it had reached the marker.
    pub reached_by_estimate: usize,
    /// Falls.
    pub falls: usize,
    /// Mean time of the successes, seconds.
    pub mean_time_s: Option<f64>,
    /// Mean final distance over all trials, metres.
    pub mean_final_distance_m: f64,
    /// Mean absolute final heading error over all trials, degrees.
    pub mean_heading_error_deg: f64,
}

impl TaskSummary {
    /// The summary of a task's trials.
    pub fn of(rows: &[TaskTrial]) -> TaskSummary {
        let n = rows.len().max(1) as f64;
        let times: Vec<f64> = rows
            .iter()
            .filter(|r| r.success)
            .map(|r| r.time_s)
            .collect();
        TaskSummary {
            trials: rows.len(),
            successes: times.len(),
            reached_by_estimate: rows.iter().filter(|r| r.reached_by_estimate).count(),
            falls: rows.iter().filter(|r| r.fell).count(),
            mean_time_s: (!times.is_empty())
                .then(|| times.iter().sum::<f64>() / times.len() as f64),
            mean_final_distance_m: rows.iter().map(|r| r.final_distance_m).sum::<f64>() / n,
            mean_heading_error_deg: rows
                .iter()
                .map(|r| r.final_heading_error_deg.abs())
                .sum::<f64>()
                / n,
        }
    }
}

/// A task's whole evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskReport {
    /// The task's name (`task:DIR`).
    pub task: String,
    /// Start perturbation, degrees a joint.
    pub perturb_deg: f64,
    /// Root seed of the trials.
    pub seed: u64,
    /// One row a trial.
    pub rows: Vec<TaskTrial>,
    /// The summary.
    pub summary: TaskSummary,
}

/// Runs `trials` greedy episodes of the task in `dir` (trial k seeded
/// `derive_seed_indexed(seed, "task-trial", k)`), each from StandInit perturbed by up
/// to `perturb_deg`, on `sim` (its sensor noise included); trial 0 recorded as a
/// replay with its marker when `record` is set.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_task(
    dir: &Path,
    robot: &RobotModel,
    sim: &SimConfig,
    fall: FallDetection,
    trials: usize,
    seed: u64,
    perturb_deg: f64,
    record: bool,
    progress: &mut dyn FnMut(&TaskTrial),
) -> Result<(TaskReport, Option<Replay>)> {
    if trials == 0 || trials > 10_000 {
        return Err(RunError::invalid(
            "trials",
            trials,
            "give 1 to 10000 trials",
        ));
    }
    let mut task = LearnedTask::load(dir)?;
    let mut env = task.env(robot, sim, fall, perturb_deg)?;
    let name = format!("task:{}", task.dir.display());
    let (reach, tolerance) = (
        task.file.config.reach_m,
        task.file.config.heading_tolerance_deg,
    );
    let mut rows = Vec::with_capacity(trials);
    let mut replay = None;
    for k in 0..trials {
        let trial_seed = gait_learn::derive_seed_indexed(seed, "task-trial", k as u64);
        let (info, ran) = if record && k == 0 {
            // The reset places the marker, which the replay draws.
            let obs = env.reset(Some(trial_seed))?;
            let mut r = Replay::new(&name, env.world());
            let (at, heading) = env.marker_world();
            r.set_marker(at, heading);
            let out = greedy_from(&mut task.policy, &mut env, obs, &mut |w, t| r.record(w, t))?;
            replay = Some(r);
            out
        } else {
            greedy_run(&mut task.policy, &mut env, trial_seed, &mut |_, _| {})?
        };
        let m = env.marker();
        let row = TaskTrial {
            trial: k,
            seed: trial_seed,
            marker_m: m.xy_m,
            goal_heading_deg: m.heading_rad.to_degrees(),
            success: !info.fell
                && info.truth_distance_m <= reach
                && info.truth_heading_error_deg.abs() <= tolerance,
            reached_by_estimate: info.reached,
            fell: info.fell,
            time_s: info.time_s,
            final_distance_m: info.truth_distance_m,
            final_heading_error_deg: info.truth_heading_error_deg,
            activities: ran,
        };
        if let Some(r) = replay.as_mut().filter(|_| k == 0) {
            r.summary = format!(
                "marker {:.2} m away: {} in {:.1} s, {:.1} cm from it, facing {:.0}° off{}",
                m.xy_m[0].hypot(m.xy_m[1]),
                if row.success {
                    "reached"
                } else {
                    "not reached"
                },
                row.time_s,
                100.0 * row.final_distance_m,
                row.final_heading_error_deg.abs(),
                if row.fell { ", fell" } else { "" }
            );
        }
        progress(&row);
        rows.push(row);
    }
    let summary = TaskSummary::of(&rows);
    Ok((
        TaskReport {
            task: name,
            perturb_deg,
            seed,
            rows,
            summary,
        },
        replay,
    ))
}

/// Where a task run keeps its learner (network, checkpoints, metrics), inside the run
/// directory.
pub const TASK_DIR: &str = "task";

/// The preset tables a task run reads.
pub const TASK_TABLES: &[&str] = &["sim", "fall", "walk_dqn", "goto"];

/// A `task learn goto` run.
pub struct TaskJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The settings (`[goto]`; the learner is `[walk_dqn]` with `goto.total_steps`).
    pub preset: &'a Preset,
    /// The preset's name.
    pub preset_name: &'a str,
    /// The folder of learned activities, one subfolder each (`turn_left/`, ...).
    pub activities: &'a Path,
    /// Root seed.
    pub seed: u64,
    /// The run directory.
    pub out: &'a Path,
    /// A trained fall module given by the user, in place of building one.
    pub fall_module: Option<crate::runner::fall::FallModule>,
    /// Trials after learning (markers drawn from the trials' seeds, the start
    /// perturbed by up to 2° a joint).
    pub trials: usize,
    /// Set by Ctrl-C.
    pub stop: Option<&'a std::sync::atomic::AtomicBool>,
}

/// What `task learn goto` writes to `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskRunSummary {
    /// The preset's name.
    pub preset: String,
    /// Root seed.
    pub seed: u64,
    /// The activities' folder.
    pub activities: String,
    /// The actions, in order.
    pub actions: Vec<Activity>,
    /// How long an action runs its activity, seconds.
    pub option_s: f64,
    /// How long an action that changes the activity first holds StandInit, seconds
    /// ([`GotoConfig::settle_s`]; absent, 0, in a summary written before the hold).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub settle_s: f64,
    /// How long an activity runs before it holds StandInit again when the task goes on
    /// choosing it, seconds ([`GotoConfig::resettle_after_s`]; absent, 0: never).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub resettle_after_s: f64,
    /// Markers the kept check reached, of those it tried.
    pub kept_reached: Option<[usize; 2]>,
    /// Environment steps until a check first reached a marker.
    pub iterations_to_converge: Option<u64>,
    /// Environment steps of the run.
    pub env_steps: u64,
    /// Wall time of this invocation, trials included, seconds.
    pub wall_seconds: f64,
    /// The trials' summary.
    pub trials: TaskSummary,
}

/// Runs `task learn goto`: claims the directory, learns (or resumes, or reads back),
/// runs the trials (trial 0 as a replay with its marker) and writes the summary.
pub fn run_task(
    job: TaskJob<'_>,
    progress: &dyn crate::runner::progress::Progress,
) -> Result<(TaskRunSummary, TaskReport)> {
    let (robot, preset, out) = (job.robot, job.preset, job.out);
    let goto: GotoConfig = preset.table()?;
    preset.validate_learners()?;
    if job.trials == 0 || job.trials > 10_000 {
        return Err(RunError::argument(
            "--trials",
            job.trials,
            "give 1 to 10000 trials",
        ));
    }
    // The activities are loaded before anything is written: a missing one is named.
    load_walkers(job.activities, &goto, robot)?;
    // The run records its table whole, as a resume reads it.
    let whole = preset.with_table_defaults::<GotoConfig>()?;
    let (_lock, fall) = crate::runner::prologue::RunStart {
        out,
        kind: "task",
        robot,
        preset: &whole,
        preset_name: job.preset_name,
        seed: job.seed,
        extra: &[
            "learns = \"goto\"".to_owned(),
            format!("activities = {:?}", job.activities.display().to_string()),
        ],
        tables: TASK_TABLES,
        poses: None,
    }
    .claim_with_fall(job.fall_module.clone(), progress)?;
    let start = std::time::Instant::now();
    let learner = goto.learner(preset);
    progress.stage("goto", learner.total_steps(), "steps");
    let check_every_steps = goto.eval_every_steps;
    let mut level = GotoLevel::new(robot, preset, goto, job.activities, &fall);
    let plan = crate::runner::level::LevelPlan {
        learner,
        check_every_steps,
        restart_every_steps: 0,
        seed: gait_learn::derive_seed_indexed(job.seed, "goto", 0),
    };
    let task_dir = out.join(TASK_DIR);
    let file = crate::runner::level::run_level(&mut level, &plan, &task_dir, job.stop, progress)?
        .into_result();
    progress.finish();
    progress.stage("trials", job.trials as u64, "trials");
    let (report, replay) = evaluate_task(
        out,
        robot,
        &preset.sim,
        // Trials are judged by ground truth, as every gait's.
        FallDetection::GroundTruth,
        job.trials,
        job.seed,
        2.0,
        true,
        &mut |_| progress.inc(1),
    )?;
    progress.finish();
    crate::runner::rundir::write_json(&out.join("trials.json"), &report)?;
    if let Some(r) = replay {
        crate::runner::rundir::write_atomic(
            &out.join(crate::levels::walk_run::REPLAY_FILE),
            r.to_html().as_bytes(),
        )?;
    }
    let summary = TaskRunSummary {
        preset: job.preset_name.to_owned(),
        seed: job.seed,
        activities: job.activities.display().to_string(),
        actions: file.config.activities.clone(),
        option_s: file.config.option_s,
        settle_s: file.config.settle_s,
        resettle_after_s: file.config.resettle_after_s,
        kept_reached: file.kept.as_ref().map(|k| [k.reached, k.tried]),
        iterations_to_converge: file.iterations_to_converge,
        env_steps: file.steps,
        wall_seconds: start.elapsed().as_secs_f64(),
        trials: report.summary.clone(),
    };
    crate::runner::rundir::write_json(&out.join(crate::runner::rundir::SUMMARY_FILE), &summary)?;
    Ok((summary, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_reads_its_table_from_the_preset() {
        let (_, gait) = Preset::load("gait").unwrap();
        let goto: GotoConfig = gait.table().unwrap();
        assert_eq!(goto.odometry, gait_sim::StancePoint::Pressure);
        assert_eq!(goto.settle_s, 0.8);
        assert_eq!(goto.resettle_after_s, 2.4);
        let paper: GotoConfig = Preset::load("paper").unwrap().1.table().unwrap();
        assert_eq!((paper.settle_s, paper.resettle_after_s), (0.0, 0.0));
        // A typo or a bad value is named with its table.
        let typo = Preset::parse(
            "[goto]
option_ss = 1.0
",
        )
        .unwrap();
        let err = typo.table::<GotoConfig>().unwrap_err().chain().to_string();
        assert!(err.contains("option_ss") && err.contains("[goto]"), "{err}");
        let bad = Preset::parse(
            "[goto]
option_s = 0.0
",
        )
        .unwrap();
        let err = bad.table::<GotoConfig>().unwrap_err().to_string();
        assert!(err.contains("goto.option_s"), "{err}");
        let budget = Preset::parse(
            "[goto]
total_steps = 0
",
        )
        .unwrap();
        let err = budget
            .table::<GotoConfig>()
            .unwrap_err()
            .chain()
            .to_string();
        assert!(err.contains("goto.total_steps"), "{err}");
        // A preset read from a file names the file.
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("bad.toml");
        std::fs::write(&file, "[goto]\noption_s = 0.0\n").unwrap();
        let (_, from_file) = Preset::load(file.to_str().unwrap()).unwrap();
        let err = from_file
            .table::<GotoConfig>()
            .unwrap_err()
            .chain()
            .to_string();
        assert!(
            err.contains("bad.toml") && err.contains("goto.option_s"),
            "{err}"
        );
    }

    #[test]
    fn a_task_run_records_its_table_whole_and_resumes_only_on_the_same_values() {
        use crate::runner::rundir::claim_run_dir;
        let dir = tempfile::tempdir().unwrap();
        let whole = |text: &str| {
            Preset::parse(text)
                .unwrap()
                .with_table_defaults::<GotoConfig>()
                .unwrap()
        };
        let first = whole("");
        assert!(first.to_toml().contains("[goto]"), "{}", first.to_toml());
        drop(claim_run_dir(dir.path(), "", &first, TASK_TABLES).unwrap());
        // The same values, one of them written out, resume.
        let option_s = GotoConfig::default().option_s;
        let same = whole(&format!("[goto]\noption_s = {option_s:?}\n"));
        drop(claim_run_dir(dir.path(), "", &same, TASK_TABLES).unwrap());
        // Another value does not.
        let other = whole("[goto]\noption_s = 2.0\n");
        let err = claim_run_dir(dir.path(), "", &other, TASK_TABLES).unwrap_err();
        assert!(err.to_string().contains("option_s"), "{err}");
    }

    #[test]
    fn a_task_runs_trials_by_the_wall_it_learned_with() {
        let dir = std::env::temp_dir().join(format!("gaitlab-unit-{}-wall", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let config = dir.join("config.toml");
        std::fs::write(
            &config,
            "# a task run\nseed = 0\n[sim]\nwall_distance_m = 3.0\n",
        )
        .unwrap();
        assert_eq!(trained_wall_m(&dir).unwrap(), Some(3.0));
        std::fs::write(&config, "seed = 0\n").unwrap();
        assert_eq!(trained_wall_m(&dir).unwrap(), None);
        std::fs::write(&config, "[sim]\nwall_distance_m = \"far\"\n").unwrap();
        let err = trained_wall_m(&dir).unwrap_err().to_string();
        assert!(
            err.contains("config.toml") && err.contains("wall_distance_m"),
            "{err}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_task_file_whose_activities_are_cut_to_one_is_refused_at_load() {
        use gait_learn::nn::{Activation, Init, Mlp, MlpConfig};
        use rand::SeedableRng;
        let root = tempfile::tempdir().unwrap();
        let task_dir = root.path().join(TASK_DIR);
        std::fs::create_dir_all(&task_dir).unwrap();
        // A network of the six moves, as `task learn goto` saves it.
        let net = MlpConfig::new(
            GOTO_OBSERVATION_SIZE,
            &[(8, Activation::Tanh), (6, Activation::Linear)],
            Init::TorchDefault,
        );
        let mlp = Mlp::new(net, &mut rand_chacha::ChaCha8Rng::seed_from_u64(0)).unwrap();
        GreedyPolicy::new(mlp)
            .save(&task_dir.join(TASK_NET))
            .unwrap();
        let task = |activities: Vec<Activity>| TaskFile {
            config: GotoConfig {
                activities,
                ..GotoConfig::default()
            },
            activities_dir: root.path().join("acts"),
            kept: None,
            iterations_to_converge: None,
            steps: 0,
            wall_s: 0.0,
            physics: PhysicsSteps::default(),
        };
        let file = task_dir.join(TASK_FILE);
        crate::runner::rundir::write_json(&file, &task(Activity::MOVES.to_vec())).unwrap();
        assert!(LearnedTask::load(root.path()).is_ok());
        crate::runner::rundir::write_json(&file, &task(vec![Activity::WalkForward])).unwrap();
        let err = LearnedTask::load(root.path()).err().unwrap().to_string();
        assert!(
            err.contains("invalid task file")
                && err.contains(TASK_FILE)
                && err.contains("config.activities = [\"walk_forward\"]")
                && err.contains("6 outputs"),
            "{err}"
        );
        crate::runner::rundir::write_json(
            &file,
            &TaskFile {
                config: GotoConfig {
                    option_s: 1e9,
                    ..GotoConfig::default()
                },
                ..task(Activity::MOVES.to_vec())
            },
        )
        .unwrap();
        let err = LearnedTask::load(root.path()).err().unwrap().to_string();
        assert!(
            err.contains(TASK_FILE) && err.contains("goto.option_s") && err.contains("1000000000"),
            "{err}"
        );
    }

    #[test]
    fn a_hold_between_activities_is_refused_outside_its_range() {
        for bad in [-0.1, 5.5, f64::NAN] {
            let c = GotoConfig {
                settle_s: bad,
                ..GotoConfig::default()
            };
            let err = c.validate().unwrap_err().to_string();
            assert!(err.contains("goto.settle_s"), "{err}");
        }
        for good in [0.0, 0.4, 5.0] {
            let c = GotoConfig {
                settle_s: good,
                ..GotoConfig::default()
            };
            c.validate().unwrap();
        }
        let held = |settle_s, resettle_after_s| GotoConfig {
            settle_s,
            resettle_after_s,
            ..GotoConfig::default()
        };
        for bad in [-1.0, 61.0, f64::NAN] {
            let err = held(0.8, bad).validate().unwrap_err().to_string();
            assert!(err.contains("goto.resettle_after_s"), "{err}");
        }
        let err = held(0.0, 1.2).validate().unwrap_err().to_string();
        assert!(
            err.contains("goto.resettle_after_s = 1.2") && err.contains("goto.settle_s"),
            "{err}"
        );
        held(0.8, 1.2).validate().unwrap();
        held(0.0, 0.0).validate().unwrap();
    }

    #[test]
    fn markers_are_drawn_in_range_and_by_seed() {
        let c = GotoConfig::default();
        let mut bearings = Vec::new();
        for seed in 0..200 {
            let m = Marker::draw(&c, seed);
            let d = m.xy_m[0].hypot(m.xy_m[1]);
            assert!((0.5 - 1e-12..=2.0 + 1e-12).contains(&d), "{d}");
            assert!(m.heading_rad.abs() <= std::f64::consts::PI + 1e-12);
            assert_eq!(m, Marker::draw(&c, seed));
            bearings.push(m.xy_m[1].atan2(m.xy_m[0]));
        }
        // Markers come from every side.
        assert!(bearings.iter().any(|&b| b > 2.5) && bearings.iter().any(|&b| b < -2.5));
        assert!(bearings.iter().any(|&b| b.abs() < 0.5));
        // A range of one value is that value.
        let fixed = GotoConfig {
            marker_distance_m: [1.0, 1.0],
            marker_bearing_deg: [90.0, 90.0],
            goal_heading_deg: [0.0, 0.0],
            ..GotoConfig::default()
        };
        let m = Marker::draw(&fixed, 7);
        assert!(m.xy_m[0].abs() < 1e-12 && (m.xy_m[1] - 1.0).abs() < 1e-12 && m.heading_rad == 0.0);
    }

    #[test]
    fn settings_are_checked_by_name() {
        let err = |c: GotoConfig| c.validate().unwrap_err().to_string();
        assert!(GotoConfig::default().validate().is_ok());
        let e = err(GotoConfig {
            activities: vec![Activity::TurnLeft, Activity::TurnLeft],
            ..GotoConfig::default()
        });
        assert!(
            e.contains("goto.activities") && e.contains("turn_left") && e.contains("twice"),
            "{e}"
        );
        let e = err(GotoConfig {
            marker_distance_m: [2.0, 1.0],
            ..GotoConfig::default()
        });
        assert!(
            e.contains("goto.marker_distance_m") && e.contains("[2.0, 1.0]"),
            "{e}"
        );
        let e = err(GotoConfig {
            max_episode_s: 0.5,
            ..GotoConfig::default()
        });
        assert!(e.contains("goto.max_episode_s = 0.5"), "{e}");
        let e = err(GotoConfig {
            goal_heading_deg: [-200.0, 0.0],
            ..GotoConfig::default()
        });
        assert!(e.contains("goto.goal_heading_deg"), "{e}");
        let e = err(GotoConfig {
            stop_margin_m: 0.1,
            ..GotoConfig::default()
        });
        assert!(
            e.contains("goto.stop_margin_m = 0.1") && e.contains("reach_m"),
            "{e}"
        );
        let e = err(GotoConfig {
            stop_margin_deg: -1.0,
            ..GotoConfig::default()
        });
        assert!(e.contains("goto.stop_margin_deg = -1"), "{e}");
    }
}
