//! The walking engine: commands in, joint targets out, one call per control tick.
//!
//! States of the walk ([`Phase`]): `Standing` at StandInit until a command; a
//! `Transition` that lowers (or raises) the torso from StandInit to the walking
//! height while the preview controller already starts the CoM's swing along the
//! plan; `Walking` through the footstep plan; `Stopped` at the walking posture,
//! ready for another command.
//!
//! The world frame has its origin on the floor, midway between the ankles at
//! StandInit, x forward, y left, z up. The body the legs' inverse kinematics places is
//! the torso, kept upright, at the fixed walking height; the CoM is the torso origin
//! plus a constant offset (a simplification: the real CoM moves with the legs).

use gait_robot::{JointId, Joints, LegJoints, RobotModel, Side};

use crate::error::WalkError;
use crate::footstep::{FootPlace, FootState, FootstepPlan};
use crate::frame::{Pose, mat_vec, rot_z};
use crate::kinematics::{LegAngles, LegGeometry, forward, solve_legs};
use crate::pendulum::CartTable;
use crate::preview::{AxisController, PreviewGains};
use crate::settings::WalkSettings;
use crate::stabilizer::{Correction, Measured, correction};
use crate::swing::blend;
use crate::touchdown::{StepTimer, Timing, TouchdownCounts, sole_height_above_other};

/// Where the walk is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// At StandInit, nothing commanded yet.
    Standing,
    /// Moving from StandInit to the walking posture (the CoM already follows the
    /// preview of the plan).
    Transition,
    /// Stepping through the plan.
    Walking,
    /// The plan is done; holding the walking posture.
    Stopped,
}

/// What to walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WalkCommand {
    /// Straight ahead for this distance, metres (the last step is shortened to land
    /// on it exactly).
    Distance(f64),
    /// Straight ahead with full steps, as many as fit, with start and end double
    /// support, in this time, seconds (the StandInit transition comes before it).
    Duration(f64),
    /// By velocity (forward, sideways, turning) for this time, seconds: as many
    /// steps as fit, as [`Duration`](Self::Duration); the path the feet follow is
    /// steered by the heading feedback when it is on.
    Velocity(crate::path::Velocity, f64),
}

/// One tick's output: the servo targets and the plan, for logging.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkTick {
    /// Engine time of this tick, seconds since the engine was built.
    pub time_s: f64,
    /// Phase of this tick.
    pub phase: Phase,
    /// Joint targets, radians, all 26 joints (arms and head at StandInit), clamped to
    /// the joint ranges; LHipYawPitch = RHipYawPitch.
    pub joints: Joints<f64>,
    /// Joints whose target had to be clamped to its range this tick.
    pub clamped: Vec<JointId>,
    /// False if a leg's ankle was out of reach this tick.
    pub reachable: bool,
    /// Planned CoM, world `[x, y, z]`, metres.
    pub com: [f64; 3],
    /// ZMP reference of the plan, world `[x, y]`, metres.
    pub zmp_ref: [f64; 2],
    /// ZMP of the cart-table model for the planned CoM, world `[x, y]`, metres.
    pub zmp_model: [f64; 2],
    /// Torso pose the legs were solved for (world).
    pub torso: Pose,
    /// Left and right foot (world).
    pub feet: [FootState; 2],
}

/// The LIPM / ZMP preview-control walking engine.
#[derive(Debug, Clone)]
pub struct WalkEngine {
    settings: WalkSettings,
    geom: LegGeometry,
    legs: [LegJoints; 2],
    /// Joints that follow another's motor, with their leader.
    couplings: Vec<(JointId, JointId)>,
    /// Whether one leg's hip yaw follows the other's motor (the NAO's HipYawPitch).
    shared_hip_yaw: bool,
    stand_init: Joints<f64>,
    ranges: Joints<[f64; 2]>,
    model: CartTable,
    gains: PreviewGains,
    tick: u64,
    phase: Phase,
    axes: [AxisController; 2],
    feet: [FootPlace; 2],
    stand_torso: [f64; 3],
    plan: Option<FootstepPlan>,
    /// Tick at which the transition (if any) began and the plan begins.
    transition_start: u64,
    plan_start: u64,
    /// The next step the heading feedback steers at its start.
    next_steer: usize,
    /// The gyro, low-pass filtered, rad/s.
    gyro: [f64; 3],
    /// The last tick's joint targets before the servo lead (for its extrapolation).
    last_joints: Option<Joints<f64>>,
    /// The FSR timing of the steps and the ground under the feet.
    timer: StepTimer,
    /// How far the torso rides above its walking height for the ground, metres.
    lift_m: f64,
}

impl WalkEngine {
    /// Builds the engine for a robot: its legs (joints by role, geometry), couplings,
    /// StandInit and joint ranges from the model. StandInit must have both soles flat
    /// and level.
    pub fn new(settings: WalkSettings, robot: &RobotModel) -> Result<WalkEngine, WalkError> {
        settings.validate()?;
        let geom = robot.leg_geometry;
        let (stand_init, ranges, legs) = (robot.stand_init, robot.joint_range, robot.legs);
        let [l, r] = legs.map(|leg| leg.hip_yaw);
        let shared_hip_yaw =
            robot.joints.follows(r) == Some(l) || robot.joints.follows(l) == Some(r);
        let couplings = robot
            .joints
            .ids()
            .filter_map(|j| robot.joints.follows(j).map(|l| (j, l)))
            .collect();
        let model = CartTable {
            dt: settings.dt_s,
            z_c: settings.com_height(),
        };
        let gains = PreviewGains::new(
            &model,
            settings.preview_q_e,
            settings.preview_r,
            settings.horizon_ticks(),
        )
        .ok_or(WalkError::GainsDiverged {
            z_c: model.z_c,
            dt: model.dt,
        })?;
        let soles = Side::BOTH.map(|s| {
            forward(
                &geom,
                s,
                &LegAngles::from_joints(&stand_init, &legs[s.index()]),
            )
        });
        let mid = |k: usize| 0.5 * (soles[0].position[k] + soles[1].position[k]);
        let stand_torso = [-mid(0), -mid(1), -mid(2)];
        let feet = soles.map(|p| FootPlace {
            x: p.position[0] + stand_torso[0],
            y: p.position[1] + stand_torso[1],
            yaw: p.yaw(),
        });
        let com = [stand_torso[0] + settings.com_offset_x_m, stand_torso[1]];
        Ok(WalkEngine {
            settings,
            geom,
            legs,
            couplings,
            shared_hip_yaw,
            stand_init,
            ranges,
            model,
            gains,
            tick: 0,
            phase: Phase::Standing,
            axes: com.map(AxisController::at_rest),
            feet,
            stand_torso,
            plan: None,
            transition_start: 0,
            plan_start: 0,
            next_steer: 0,
            gyro: [0.0; 3],
            last_joints: None,
            timer: StepTimer::default(),
            lift_m: 0.0,
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &WalkSettings {
        &self.settings
    }

    /// The preview gains in use.
    pub fn gains(&self) -> &PreviewGains {
        &self.gains
    }

    /// Control tick, seconds.
    pub fn dt(&self) -> f64 {
        self.settings.dt_s
    }

    /// Current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The current (or last) plan.
    pub fn plan(&self) -> Option<&FootstepPlan> {
        self.plan.as_ref()
    }

    /// How the steps have landed so far, by the FSR timing (all 0 when it is off).
    pub fn touchdowns(&self) -> TouchdownCounts {
        self.timer.counts
    }

    /// The ground height under the left and right foot the FSR timing has measured,
    /// metres (0 without `touchdown.ground_from_legs`).
    pub fn ground_m(&self) -> [f64; 2] {
        self.timer.ground_m
    }

    /// Plan time of this tick, seconds: ticks since the plan began, moved by the
    /// steps the FSRs ended early or held (negative in the transition).
    fn plan_time(&self) -> f64 {
        (self.tick as f64 - self.plan_start as f64 + self.timer.shift_ticks as f64)
            * self.settings.dt_s
    }

    /// Steady walking speed of the settings, m/s.
    pub fn expected_speed(&self) -> f64 {
        self.settings.expected_speed()
    }

    /// Plans a walk; it starts at the next tick (after the StandInit transition when
    /// standing). Refused while a walk is under way.
    pub fn command(&mut self, cmd: WalkCommand) -> Result<&FootstepPlan, WalkError> {
        if matches!(self.phase, Phase::Transition | Phase::Walking) {
            return Err(WalkError::BadCommand {
                reason: "a walk is under way",
                value: self.tick as f64,
            });
        }
        let s = &self.settings;
        if let WalkCommand::Velocity(v, seconds) = cmd {
            let probe = WalkSettings {
                velocity: Some(v),
                ..s.clone()
            };
            probe.validate()?;
            let plan =
                FootstepPlan::omni(s, self.feet, v, seconds).ok_or(WalkError::BadCommand {
                    reason: "too short for one step and the closing step",
                    value: seconds,
                })?;
            return Ok(self.begin(plan));
        }
        let distance = match cmd {
            WalkCommand::Distance(d) if d.is_finite() && d >= 0.0 => d,
            WalkCommand::Distance(d) => {
                return Err(WalkError::BadCommand {
                    reason: "distance must be finite and >= 0 m",
                    value: d,
                });
            }
            WalkCommand::Velocity(..) => unreachable!("planned above"),
            WalkCommand::Duration(t) => {
                let fit = ((t - s.start_double_support_s - s.end_double_support_s)
                    / s.step_period_s
                    + 1e-9)
                    .floor();
                // One of the steps that fit is the closing step.
                if fit.is_nan() || fit < 2.0 {
                    return Err(WalkError::BadCommand {
                        reason: "too short for one step and the closing step",
                        value: t,
                    });
                }
                (fit - 1.0) * s.step_length_m
            }
        };
        let plan = FootstepPlan::straight(s, self.feet, distance);
        Ok(self.begin(plan))
    }

    /// Starts a plan: after the transition when standing, else at once.
    fn begin(&mut self, plan: FootstepPlan) -> &FootstepPlan {
        let s = &self.settings;
        self.next_steer = 0;
        self.timer.restart();
        if self.phase == Phase::Standing {
            self.phase = Phase::Transition;
            self.transition_start = self.tick;
            let ticks = (s.transition_s / s.dt_s).round() as u64;
            self.plan_start = self.tick + ticks;
            let com0 = plan.zmp_ref(0.0);
            self.axes = com0.map(AxisController::at_rest);
        } else {
            self.phase = Phase::Walking;
            self.plan_start = self.tick;
        }
        self.plan.insert(plan)
    }

    /// Ends a walk by velocity at the next step: the step after the one under way
    /// closes the feet, then the end double support. Returns whether the plan
    /// changed (not for a straight walk, nor a walk already closing or stopped).
    pub fn stop(&mut self) -> bool {
        if self.phase != Phase::Walking {
            return false;
        }
        let t = self.plan_time();
        self.plan.as_mut().is_some_and(|p| p.stop(t))
    }

    /// The feedback of a walk by velocity before this tick's plan is read: the gyro
    /// filtered, and at the start of each step the heading steered.
    fn feed_back(&mut self, measured: Option<&Measured>) {
        let f = &self.settings.feedback;
        let Some(m) = measured.filter(|_| f.enabled()) else {
            return;
        };
        let a = f.gyro_filter;
        self.gyro = [0, 1, 2].map(|k| a * self.gyro[k] + (1.0 - a) * m.gyro[k]);
        if f.heading_gain == 0.0 || !matches!(self.phase, Phase::Walking) {
            return;
        }
        let t = self.plan_time();
        let (gain, max) = (f.heading_gain, f.max_heading_step_rad);
        let Some(plan) = self.plan.as_mut() else {
            return;
        };
        if plan.step_begun(t).is_some_and(|i| i >= self.next_steer) {
            // The turn at the step's start, not the mean over the step before it:
            // averaged, 1 cm bumps fell in 4 of 100 `steady` trials instead of 2
            // (docs/baseline.md).
            let i = self.next_steer;
            let feet = plan.feet_at(t);
            let planned = 0.5 * (feet[0].place.yaw + feet[1].place.yaw);
            plan.steer(i, t, m.yaw - planned, gain, max);
            self.next_steer = i + 1;
        }
    }

    /// One control tick: the joint targets for now, then time moves on by `dt`.
    /// `measured` feeds the stabiliser (ignored unless it is enabled).
    pub fn tick(&mut self, measured: Option<&Measured>) -> WalkTick {
        let time_s = self.tick as f64 * self.settings.dt_s;
        if self.phase == Phase::Transition && self.tick >= self.plan_start {
            self.phase = Phase::Walking;
        }
        self.feed_back(measured);
        let hold = self.time_steps(measured);
        if self.settings.touchdown.enabled {
            self.measure_ground(measured);
        }
        let phase = self.phase;
        // The preview controller runs through the transition too: the first weight
        // shift needs the CoM to start swinging a few pendulum time constants
        // (sqrt(z_c / g) = 0.16 s) before the first lift-off, and the transition is
        // time the robot spends anyway.
        let (com, zmp_ref, zmp_model, feet) = match phase {
            Phase::Standing => {
                let feet = self.feet.map(|place| FootState {
                    place,
                    height_m: 0.0,
                    swinging: false,
                });
                let com = [self.axes[0].state.pos, self.axes[1].state.pos];
                (com, com, com, feet)
            }
            Phase::Transition | Phase::Walking | Phase::Stopped => self.advance_plan(),
        };
        let feet = if self.settings.touchdown.enabled {
            self.on_ground(feet)
        } else {
            feet
        };
        let yaw = 0.5 * (feet[0].place.yaw + feet[1].place.yaw);
        let off = mat_vec(
            &rot_z(yaw),
            &[
                self.settings.com_offset_x_m,
                0.0,
                self.settings.com_offset_z_m,
            ],
        );
        let mut torso = Pose::from_xyz_yaw(self.torso_position(phase, com, off), yaw);
        // Reported CoM: torso plus offset, so that it is right in the transition too.
        let com = [0, 1, 2].map(|k| torso.position[k] + off[k]);
        let soles =
            feet.map(|f| Pose::from_xyz_yaw([f.place.x, f.place.y, f.height_m], f.place.yaw));
        let fix = match (measured, phase) {
            (Some(m), Phase::Walking | Phase::Stopped) => {
                let ankles = soles.map(|p| p.translated_local([0.0, 0.0, self.geom.foot_height]));
                correction(&self.settings.stabilizer, m, &ankles, zmp_model)
            }
            _ => Correction::default(),
        };
        torso.position[0] += fix.torso_shift[0];
        torso.position[1] += fix.torso_shift[1];
        let (mut joints, reachable, mut clamped) =
            self.joint_targets(phase, &torso, &soles, &feet, &fix);
        if self.settings.servo_lead_s > 0.0 {
            let now = joints;
            if let Some(last) = self.last_joints {
                let k = self.settings.servo_lead_s / self.settings.dt_s;
                for j in joints.ids() {
                    joints[j] = now[j] + k * (now[j] - last[j]);
                }
                clamped = self.clamp(&mut joints);
            }
            self.last_joints = Some(now);
        }
        if hold {
            // The plan's clock stands still for the late foot: the next tick reads
            // the plan where this one did.
            self.timer.shift_ticks -= 1;
        }
        self.tick += 1;
        WalkTick {
            time_s,
            phase,
            joints,
            clamped,
            reachable,
            com,
            zmp_ref,
            zmp_model,
            torso,
            feet,
        }
    }

    /// Torso origin (world): StandInit, the blend to the walking posture, or the CoM
    /// minus its offset at the walking height.
    fn torso_position(&self, phase: Phase, com: [f64; 2], off: [f64; 3]) -> [f64; 3] {
        let height = if self.settings.touchdown.enabled {
            self.settings.walk_height() + self.lift_m
        } else {
            self.settings.walk_height()
        };
        let walk = [com[0] - off[0], com[1] - off[1], height];
        match phase {
            Phase::Standing => self.stand_torso,
            Phase::Transition => {
                let total = (self.plan_start - self.transition_start).max(1) as f64;
                let s = blend((self.tick - self.transition_start) as f64 / total);
                [0, 1, 2].map(|k| self.stand_torso[k] + s * (walk[k] - self.stand_torso[k]))
            }
            Phase::Walking | Phase::Stopped => walk,
        }
    }

    /// Joint targets: StandInit while standing, else the legs' IK plus the ankle
    /// corrections on the feet that are down, clamped to the ranges.
    fn joint_targets(
        &self,
        phase: Phase,
        torso: &Pose,
        soles: &[Pose; 2],
        feet: &[FootState; 2],
        fix: &Correction,
    ) -> (Joints<f64>, bool, Vec<JointId>) {
        let (mut joints, reachable) = if phase == Phase::Standing {
            (self.stand_init, true)
        } else {
            self.solve(torso, soles)
        };
        let f = &self.settings.feedback;
        let gyro = if phase == Phase::Standing {
            [0.0; 3]
        } else {
            self.gyro
        };
        for (i, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            if !feet[i].swinging {
                let leg = &self.legs[side.index()];
                joints[leg.ankle_pitch] += fix.ankle_pitch;
                joints[leg.ankle_roll] += fix.ankle_roll;
                // Gyro balance (B-Human's): a forward pitch rate turns the ankle and
                // the hip back, a rightward roll rate the ankle and hip roll left.
                // Zero gains add exactly nothing, so `normal` and `fast` are as before.
                if f.enabled() {
                    joints[leg.ankle_pitch] += f.gyro_ankle_pitch * gyro[1];
                    joints[leg.hip_pitch] += f.gyro_hip_pitch * gyro[1];
                    joints[leg.ankle_roll] += f.gyro_ankle_roll * gyro[0];
                    joints[leg.hip_roll] += f.gyro_hip_roll * gyro[0];
                }
            }
        }
        let clamped = self.clamp(&mut joints);
        (joints, reachable, clamped)
    }

    /// Runs the preview controller one tick along the plan.
    fn advance_plan(&mut self) -> ([f64; 2], [f64; 2], [f64; 2], [FootState; 2]) {
        let plan = self.plan.as_ref().expect("walking without a plan");
        let dt = self.settings.dt_s;
        // Negative in the transition, where the plan still holds its start.
        let t = self.plan_time();
        let now = plan.zmp_ref(t);
        let future: Vec<[f64; 2]> = (1..=self.gains.g_p.len())
            .map(|j| plan.zmp_ref(t + j as f64 * dt))
            .collect();
        let com = [self.axes[0].state.pos, self.axes[1].state.pos];
        let mut zmp_model = [0.0; 2];
        for (k, axis) in self.axes.iter_mut().enumerate() {
            let f: Vec<f64> = future.iter().map(|p| p[k]).collect();
            zmp_model[k] = axis.update(&self.model, &self.gains, now[k], &f);
        }
        let feet = plan.feet_at(t);
        if t >= plan.duration() {
            self.phase = Phase::Stopped;
            self.feet = plan.feet_after();
        }
        (com, now, zmp_model, feet)
    }

    /// The FSR timing of this tick ([`crate::touchdown`]): a touch-down moves the
    /// plan on to the swing's end now (and measures the ground under the foot); a
    /// late foot holds the plan, which the returned `true` asks of the tick's end.
    fn time_steps(&mut self, measured: Option<&Measured>) -> bool {
        let d = &self.settings.touchdown;
        let (Some(m), Some(plan)) = (measured, self.plan.as_ref()) else {
            return false;
        };
        if !d.enabled || self.phase != Phase::Walking {
            return false;
        }
        let swing = plan.swing_at(self.plan_time());
        match self.timer.time(d, swing, m, self.settings.dt_s) {
            Timing::OnTime => false,
            Timing::Hold => true,
            Timing::Landed(rest) => {
                self.timer.shift_ticks += rest;
                if let (true, Some(sw)) = (d.ground_from_legs, swing) {
                    self.timer.pending = Some(sw.foot);
                }
                false
            }
        }
    }

    /// The ground under the foot that landed last, measured halfway through the
    /// double support after its touch-down: then both soles are flat and loaded
    /// (at the touch-down itself the landing sole is not yet flat, and on a flat
    /// floor its height read 3.7 mm high a step, which adds up step by step).
    fn measure_ground(&mut self, measured: Option<&Measured>) {
        let d = &self.settings.touchdown;
        let (Some(foot), Some(m), Some(plan)) = (self.timer.pending, measured, self.plan.as_ref())
        else {
            return;
        };
        let Some(joints) = m.joints else { return };
        if plan
            .double_support_share(self.plan_time())
            .is_some_and(|s| s >= 0.5)
        {
            let h = sole_height_above_other(&self.geom, &self.legs, &joints, m, foot);
            self.timer.set_ground(d, foot, h);
            self.timer.pending = None;
        }
    }

    /// The feet on the measured ground: a resting foot at its ground, a swinging
    /// one from its ground to the support foot's (the best guess of the ground
    /// ahead), sunk while the plan holds for it; the torso's lift follows the mean
    /// ground (a first-order lag of 0.1 s, so that a landing does not jolt it).
    fn on_ground(&mut self, mut feet: [FootState; 2]) -> [FootState; 2] {
        let d = &self.settings.touchdown;
        let dt = self.settings.dt_s;
        let ground = self.timer.ground_m;
        let swing = self
            .plan
            .as_ref()
            .and_then(|p| p.swing_at(self.plan_time()));
        for (k, foot) in feet.iter_mut().enumerate() {
            foot.height_m += match swing {
                Some(sw) if sw.foot.index() == k => {
                    let to = ground[1 - k];
                    ground[k] + blend(sw.share) * (to - ground[k]) - self.timer.sink_m(d, dt)
                }
                _ => ground[k],
            };
        }
        let target = 0.5 * (ground[0] + ground[1]);
        self.lift_m += (target - self.lift_m) * (dt / 0.1).min(1.0);
        feet
    }

    /// Leg inverse kinematics for a torso and two sole poses (world).
    fn solve(&self, torso: &Pose, soles: &[Pose; 2]) -> (Joints<f64>, bool) {
        let inv = torso.inverse();
        let [l, r] = soles.map(|s| inv.compose(&s));
        let sol = solve_legs(&self.geom, self.shared_hip_yaw, &l, &r);
        let mut joints = self.stand_init;
        sol.left.angles.write_to(&mut joints, &self.legs[0]);
        sol.right.angles.write_to(&mut joints, &self.legs[1]);
        (joints, sol.left.reachable && sol.right.reachable)
    }

    /// Clamps every target to its range; a joint that follows another's motor takes
    /// its leader's value (the NAO's HipYawPitch: one value for both legs).
    fn clamp(&self, joints: &mut Joints<f64>) -> Vec<JointId> {
        let mut clamped = Vec::new();
        for j in joints.ids() {
            let [lo, hi] = self.ranges[j];
            let v = joints[j].clamp(lo, hi);
            if v != joints[j] {
                clamped.push(j);
                joints[j] = v;
            }
        }
        for &(j, leader) in &self.couplings {
            joints[j] = joints[leader];
        }
        clamped
    }
}
