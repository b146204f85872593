//! [`JointWalkEnv`]: the environment contract over the legs' joint targets.

use std::collections::VecDeque;

use gait_env::{BoxSpace, Env, EnvError, EnvId, Step};
use gait_robot::{Joints, RobotModel};
use gait_sim::{GroundTruth, SimConfig, World};

use super::JointWalkConfig;
use super::command::{Command, CommandClock};
use super::episode::{EpisodeDraws, EpisodeWorld, Pushes};
use super::legs::LegLayout;
use super::observation::{Observer, Reading};
use super::reward::{Motion, command_reward, reward};
use crate::{TaskError, backend, wrap_rad};

/// The environment's name; its id is `NaoJointWalk-v2`.
pub const JOINT_WALK_NAME: &str = "NaoJointWalk";

/// The environment's version: bumped by any change of reward, observation or
/// termination.
pub const JOINT_WALK_VERSION: u32 = 2;

/// The command walker's name (the environment with `commands` set); its id is
/// `NaoCommandWalk-v1`.
pub const COMMAND_WALK_NAME: &str = "NaoCommandWalk";

/// The command walker's version.
pub const COMMAND_WALK_VERSION: u32 = 1;

/// What one step did, by ground truth (for logs and evaluation, never observed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointWalkInfo {
    /// The step's torso motion, posture and feet, as the rewards read them.
    pub motion: Motion,
    /// The phase clock after the step, in [0, 1).
    pub phase: f64,
    /// Torso height above the terrain, metres.
    pub torso_height_m: f64,
    /// Distance walked along the start heading since the episode began, metres.
    pub forward_m: f64,
    /// Simulated time since the world's reset, seconds.
    pub sim_time_s: f64,
    /// The episode's randomised settings.
    pub draws: EpisodeDraws,
    /// The command in force during the step (the command walker's; none for the
    /// walk straight on).
    pub command: Option<Command>,
}

/// Ground truth at the start of an episode or of a step, to measure the step by.
#[derive(Debug, Clone, Copy)]
struct Mark {
    torso_pos: [f64; 3],
    yaw: f64,
    work_j: f64,
}

/// A walk learned by continuous control of the legs' joint targets (B-Human's
/// learned NAO walk, MuJoCo Playground's OP3 joystick): one action in [-1, 1] per
/// motorised leg joint every `control_dt_s`, the target the default posture plus
/// `action_scale_rad` x action; observed through the robot's own sensors and a
/// phase clock ([`super::observation`]); paid by named terms ([`super::reward`]);
/// terminated by a fall (ground truth), truncated by [`gait_env::TimeLimit`]
/// ([`super::joint_walk_v2`]).
pub struct JointWalkEnv {
    id: EnvId,
    config: JointWalkConfig,
    physics: EpisodeWorld,
    legs: LegLayout,
    observer: Observer,
    actions: BoxSpace,
    next_seed: u64,
    running: bool,
    // The episode so far.
    draws: EpisodeDraws,
    steps: u32,
    last_action: Vec<f32>,
    last_reading: Option<Reading>,
    pending: VecDeque<Joints<f64>>,
    // The inertial unit's last readings (gravity, gyro), oldest first: latency.
    imu_history: VecDeque<([f64; 3], [f64; 3])>,
    pushes: Pushes,
    commands: Option<CommandClock>,
    heading: f64,
    start: Mark,
    last: Mark,
    start_height_m: f64,
    start_foot_z: [f64; 2],
    // The reference's joints, in its frames' order (empty without one).
    reference_joints: Vec<gait_robot::JointId>,
    // The teacher's targets the actions are added to, with `feedforward`.
    feedforward: Option<super::Feedforward>,
}

impl JointWalkEnv {
    /// The walk of `robot` in a world built with `sim`; the config is checked first
    /// ([`JointWalkConfig::validate`]).
    pub fn new(
        robot: &RobotModel,
        sim: SimConfig,
        config: JointWalkConfig,
    ) -> Result<Self, TaskError> {
        let sim = SimConfig {
            wall_distance_m: config.wall_distance_m,
            ..sim
        };
        config.validate(&sim)?;
        let reference_joints = config.teacher_joints(robot)?.unwrap_or_default();
        let feedforward = super::Feedforward::new(robot, &config)?;
        let legs = LegLayout::new(robot, &config);
        let physics = EpisodeWorld::new(robot, sim, &legs, &config)?;
        let weight = physics.world().robot_weight_n();
        let observer = Observer::new(
            &legs,
            config.observation_noise,
            weight,
            robot.fsr_max_n,
            config.command_dims(),
        );
        let n = legs.actuated().len();
        let mark = Mark {
            torso_pos: [0.0; 3],
            yaw: 0.0,
            work_j: 0.0,
        };
        let id = if config.commands.is_some() {
            EnvId::new(COMMAND_WALK_NAME, COMMAND_WALK_VERSION)
        } else {
            EnvId::new(JOINT_WALK_NAME, JOINT_WALK_VERSION)
        };
        Ok(JointWalkEnv {
            id,
            actions: BoxSpace::new(vec![-1.0; n], vec![1.0; n]),
            draws: EpisodeDraws::of(physics.world(), &config.randomise, [0, 0], &config)?,
            config,
            physics,
            legs,
            observer,
            next_seed: 0,
            running: false,
            steps: 0,
            last_action: vec![0.0; n],
            last_reading: None,
            pending: VecDeque::new(),
            imu_history: VecDeque::new(),
            pushes: Pushes::none(),
            commands: None,
            heading: 0.0,
            start: mark,
            last: mark,
            start_height_m: 0.0,
            start_foot_z: [0.0; 2],
            reference_joints,
            feedforward,
        })
    }

    /// The settings.
    pub fn config(&self) -> &JointWalkConfig {
        &self.config
    }

    /// The legs: the joints observed and moved, and the default posture.
    pub fn legs(&self) -> &LegLayout {
        &self.legs
    }

    /// The world (for evaluation and viewers; the observation never reads its truth).
    pub fn world(&self) -> &World {
        self.physics.world()
    }

    /// `reading` as the observation sees it: its inertial unit's values those of
    /// `imu_latency_steps` control steps before (the episode's first at its start).
    fn delayed(&mut self, mut reading: Reading) -> Reading {
        let latency = self.draws.imu_latency_steps;
        if latency == 0 {
            return reading;
        }
        if self.imu_history.is_empty() {
            let first = (reading.gravity, reading.gyro);
            self.imu_history = std::iter::repeat_n(first, latency).collect();
        }
        self.imu_history.push_back((reading.gravity, reading.gyro));
        let (gravity, gyro) = self.imu_history.pop_front().expect("a reading just queued");
        reading.gravity = gravity;
        reading.gyro = gyro;
        reading
    }

    /// The phase clock after `steps` control steps, in [0, 1).
    fn phase(&self, steps: u32) -> f64 {
        self.config.phase_after(steps)
    }

    fn mark(&self, truth: &GroundTruth) -> Mark {
        Mark {
            torso_pos: truth.torso_pos,
            yaw: truth.yaw,
            work_j: self.world().positive_work_j(),
        }
    }

    /// The observation of `now`, checked finite (a diverging simulation is an error).
    fn observe(&self, now: &Reading) -> Result<Vec<f32>, EnvError> {
        let before = self.last_reading.as_ref().unwrap_or(now);
        let phase = self.phase(self.steps);
        let dt = self.config.control_dt_s;
        let parts;
        let (command, turned): (&[f64], f64) = match &self.commands {
            Some(c) => {
                parts = c.now.parts();
                (&parts, c.turned_rad)
            }
            None => (std::slice::from_ref(&self.config.target_speed_m_s), 0.0),
        };
        let x = (self.observer).observe(
            &self.legs,
            now,
            before,
            dt,
            &self.last_action,
            phase,
            command,
            turned,
        );
        match x.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(EnvError::Diverged {
                id: self.id.clone(),
                index,
                value: x[index],
            }),
            None => Ok(x),
        }
    }

    /// What the step from `self.last` to `truth` did.
    /// The mean squared difference of `joints` (encoders) from the teacher's
    /// `targets` of the step, rad^2; None without a teacher.
    fn imitation_error(&self, joints: &Joints<f64>, targets: Option<&[f64]>) -> Option<f64> {
        let targets = targets?;
        let sum: f64 = (self.reference_joints.iter().zip(targets))
            .map(|(&j, r)| (joints[j] - r).powi(2))
            .sum();
        Some(sum / targets.len().max(1) as f64)
    }

    fn motion(
        &self,
        truth: &GroundTruth,
        load: [f64; 2],
        action: &[f32],
        joints: &Joints<f64>,
        teacher: Option<&[f64]>,
    ) -> Motion {
        let dt = self.config.control_dt_s;
        let (dx, dy) = (
            truth.torso_pos[0] - self.last.torso_pos[0],
            truth.torso_pos[1] - self.last.torso_pos[1],
        );
        // The walk straight on reads its speeds along the start heading; the
        // command walker in the robot's frame, and its heading error from the
        // heading its commands have turned to.
        let (frame, target_heading) = match &self.commands {
            Some(c) => (truth.yaw, self.heading + c.turned_rad),
            None => (self.heading, self.heading),
        };
        let (s, c) = frame.sin_cos();
        let change = action
            .iter()
            .zip(&self.last_action)
            .map(|(a, b)| f64::from(a - b).powi(2));
        Motion {
            forward_m_s: (c * dx + s * dy) / dt,
            lateral_m_s: (-s * dx + c * dy) / dt,
            yaw_rate_rad_s: wrap_rad(truth.yaw - self.last.yaw) / dt,
            tilt_rad: truth.tilt,
            height_change_m: truth.torso_height_m - self.start_height_m,
            foot_rise_m: [0, 1].map(|k| truth.foot_pos[k][2] - self.start_foot_z[k]),
            load,
            work_j: self.world().positive_work_j() - self.last.work_j,
            action_change_sq: change.sum(),
            fell: self.fell(truth),
            imitation_error_rad2: self.imitation_error(joints, teacher),
            heading_error_rad: wrap_rad(truth.yaw - target_heading),
        }
    }

    /// The fall rule: the torso below a fraction of its start height, or tilted
    /// past the limit (ground truth).
    fn fell(&self, truth: &GroundTruth) -> bool {
        truth.torso_height_m < self.config.fall_height_fraction * self.start_height_m
            || truth.tilt > self.config.fall_tilt_deg.to_radians()
    }
}

impl Env for JointWalkEnv {
    type Info = JointWalkInfo;

    fn id(&self) -> &EnvId {
        &self.id
    }

    fn observation_space(&self) -> &BoxSpace {
        self.observer.space()
    }

    type Space = BoxSpace;

    fn action_space(&self) -> &BoxSpace {
        &self.actions
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        let seed = seed.unwrap_or(self.next_seed);
        self.next_seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        self.running = false;
        self.draws = (self.physics)
            .begin(seed, &self.legs, &self.config)
            .map_err(|e| backend(&self.id, e))?;
        self.observer
            .reseed(gait_env::derive_seed(seed, "observation noise"));
        let default = *self.legs.default_posture();
        self.pending = std::iter::repeat_n(default, self.draws.latency_steps).collect();
        self.steps = 0;
        self.last_action.fill(0.0);
        let truth = self.world().ground_truth();
        self.heading = truth.yaw;
        self.start = self.mark(&truth);
        self.last = self.start;
        self.start_height_m = truth.torso_height_m;
        self.start_foot_z = truth.foot_pos.map(|p| p[2]);
        self.pushes = Pushes::new(&self.config.randomise, seed, self.world().time());
        self.commands = (self.config.commands.as_ref()).map(|sampling| {
            CommandClock::new(
                sampling,
                self.config.held_command,
                seed,
                self.world().time(),
            )
        });
        self.imu_history.clear();
        let s = self.physics.world_mut().sense();
        let reading = self.observer.read(&s, &self.legs);
        let reading = self.delayed(reading);
        self.observer.start_episode(&reading);
        self.last_reading = None;
        let x = self.observe(&reading)?;
        self.last_reading = Some(reading);
        self.running = true;
        Ok(x)
    }

    fn step(&mut self, action: Vec<f32>) -> Result<Step<JointWalkInfo>, EnvError> {
        if !self.running {
            return Err(EnvError::NeedsReset {
                id: self.id.clone(),
            });
        }
        // Refused before anything changes.
        self.actions.check_action(&action)?;
        let robot = self.world().robot();
        // The teacher where the step ends under the command in force: what the
        // feed-forward adds the actions to and `imitation` pays after the step.
        let command = self.commands.as_ref().map(|c| &c.now);
        let teacher = self
            .config
            .teacher_targets(command, self.phase(self.steps + 1));
        let scale = self.config.action_scale_rad;
        let targets = match (&self.feedforward, &teacher) {
            (Some(f), Some(t)) => f.targets(&self.legs, robot, t, &action, scale),
            _ => (self.legs).targets(robot, &action, scale),
        };
        // Latency: a target waits `latency_steps` control steps in the queue.
        self.pending.push_back(targets);
        let sent = self.pending.pop_front().expect("the target just queued");
        let world = self.physics.world_mut();
        world.set_targets_clamped(&sent);
        // The episode's physics step may be one of the randomisation's.
        let stepped = (self.pushes)
            .apply_due(world, &self.config.randomise)
            .and_then(|()| world.step_n(self.draws.physics_steps_per_control));
        if let Err(e) = stepped {
            self.running = false;
            return Err(backend(&self.id, e));
        }
        self.steps += 1;
        let s = self.physics.world_mut().sense();
        let truth = self.world().ground_truth();
        let weight = self.world().robot_weight_n();
        let load = s.fsr.map(|f| f.total() / weight);
        let phase = self.phase(self.steps);
        let command = self.commands.map(|c| c.now);
        if let Some(c) = &mut self.commands {
            c.turn(self.config.control_dt_s);
        }
        let motion = self.motion(&truth, load, &action, &s.joints, teacher.as_deref());
        let w = &self.config.rewards;
        let reward = match &command {
            Some(c) => command_reward(w, c, phase, &motion),
            None => reward(w, self.config.target_speed_m_s, phase, &motion),
        };
        if let (Some(c), Some(sampling)) = (&mut self.commands, &self.config.commands) {
            c.redraw_if_due(sampling, self.physics.world().time());
        }
        let reading = self.observer.read(&s, &self.legs);
        let reading = self.delayed(reading);
        if let Some(c) = &mut self.commands {
            c.leash(self.observer.heading_rad(&reading));
        }
        self.last_action = action;
        let observation = self.observe(&reading);
        self.last_reading = Some(reading);
        self.last = self.mark(&truth);
        let observation = observation.inspect_err(|_| self.running = false)?;
        let (dx, dy) = (
            truth.torso_pos[0] - self.start.torso_pos[0],
            truth.torso_pos[1] - self.start.torso_pos[1],
        );
        let info = JointWalkInfo {
            motion,
            phase,
            torso_height_m: truth.torso_height_m,
            forward_m: self.heading.cos() * dx + self.heading.sin() * dy,
            sim_time_s: self.world().time(),
            draws: self.draws,
            command,
        };
        self.running = !motion.fell;
        Ok(Step {
            observation,
            reward,
            terminated: motion.fell,
            truncated: false,
            info,
        })
    }
}
