//! The walk's reward as named terms, from what one control step did.
//!
//! | term | value per control step | reads |
//! | --- | --- | --- |
//! | `progress` | `w clamp(v_x / target, -1, 1)` | ground truth torso displacement |
//! | `turn` | command walker only: `w exp(-(yaw rate - command)^2 / sigma^2)` | ground truth |
//! | `turn_progress` | command walker only: `w clamp(yaw rate / command, 0, 1)` | ground truth |
//! | | with `progress_tent`, the command walker's two shares `r` pay `clamp(min(r, 2 - r), 0, 1)` | |
//! | `velocity` | `w exp(-(v_x - target)^2 / sigma^2)` | ground truth torso displacement |
//! | `lateral` | `-w v_y^2` | ground truth |
//! | `yaw_rate` | `-w (d yaw / dt)^2` | ground truth |
//! | `heading` | `-w (yaw - yaw_start)^2` | ground truth |
//! | `upright` | `-w tilt^2` | ground truth |
//! | `height` | `-w (h - h_start)^2` | ground truth |
//! | `gait` | `w clamp(load_stance - load_swing, -1, 1)` | the FSRs, the phase clock |
//! | `clearance` | `w clamp(rise_swing / target, 0, 1)` | ground truth foot height |
//! | `action_rate` | `-w abs(a_t - a_{t-1})^2` | the actions |
//! | `work` | `-w` x positive actuator work, J | the simulator's work counter |
//! | `imitation` | `w exp(-mean_j (q_j - q_ref_j(phase))^2 / sigma^2)` | encoders, the reference |
//! | `alive` | `w` while up | |
//! | `floor` | with `positive_only`: what lifts the step's sum of the terms above to 0 | |
//! | `fall` | `-w` on the step that falls | ground truth |
//!
//! The command walker ([`command_reward`]) reads the speeds in the robot's frame
//! against the command's: `progress` along the command's direction, `velocity` the
//! kernel on both speeds, `lateral` and `yaw_rate` off the command, and `heading`
//! off the heading its yaw rates have turned to.
//!
//! The phase clock puts the left foot in swing in the first half of each cycle and
//! the right foot in the second ([`swing_foot`]).

use gait_env::Reward;
use gait_robot::Side;

use super::JointWalkRewards;
use super::command::{Command, STILL_M_S, STILL_RAD_S};

/// What one control step did, as the rewards read it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Torso speed along the start heading, m/s (displacement over the step).
    pub forward_m_s: f64,
    /// Torso speed across the start heading (left +), m/s.
    pub lateral_m_s: f64,
    /// Torso yaw rate (left +), rad/s.
    pub yaw_rate_rad_s: f64,
    /// Torso tilt from the vertical, radians.
    pub tilt_rad: f64,
    /// Torso height minus its height at the episode's start, metres.
    pub height_change_m: f64,
    /// Each foot's (left, right) rise over its height at the episode's start, metres.
    pub foot_rise_m: [f64; 2],
    /// Each foot's FSR sum over the body weight (what the robot senses).
    pub load: [f64; 2],
    /// The actuators' positive work during the step, joules.
    pub work_j: f64,
    /// `|a_t - a_{t-1}|^2` of the actions.
    pub action_change_sq: f64,
    /// The robot fell in this step.
    pub fell: bool,
    /// The torso's yaw from its start heading, radians (ground truth).
    pub heading_error_rad: f64,
    /// The mean squared difference of the joints from the reference at this
    /// step's phase, rad^2 (None without a reference).
    pub imitation_error_rad2: Option<f64>,
}

/// The foot the phase clock puts in swing at `phase` (in [0, 1)): the left in the
/// first half of the cycle, the right in the second.
///
/// ```
/// use gait_tasks::Side;
/// use gait_tasks::joint_walk::reward::swing_foot;
/// assert_eq!(swing_foot(0.25), Side::Left);
/// assert_eq!(swing_foot(0.5), Side::Right);
/// ```
pub fn swing_foot(phase: f64) -> Side {
    if phase < 0.5 { Side::Left } else { Side::Right }
}

fn sq(x: f64) -> f32 {
    (x * x) as f32
}

/// The named terms of one step with weights `w`, command `target_m_s` and the
/// phase clock at `phase`.
pub fn reward(w: &JointWalkRewards, target_m_s: f64, phase: f64, m: &Motion) -> Reward {
    let speed_error = (m.forward_m_s - target_m_s) / w.velocity_sigma_m_s;
    // Progress pays every bit of speed up to the command, so that the first
    // shuffles forward are paid (the narrow kernel alone pays standing 0.02 and a
    // shuffle at 5 cm/s 0.1); the kernel then pays matching the command.
    let progress = (m.forward_m_s / target_m_s).clamp(-1.0, 1.0) as f32;
    let tracking = Reward::new()
        .with("progress", w.progress * progress)
        .with(
            "velocity",
            w.velocity * (-speed_error * speed_error).exp() as f32,
        )
        .with("lateral", -w.lateral * sq(m.lateral_m_s))
        .with("yaw_rate", -w.yaw_rate * sq(m.yaw_rate_rad_s))
        .with("heading", -w.heading * sq(m.heading_error_rad));
    body_terms(tracking, w, phase, m, true)
}

/// The command walker's terms of one step: `command` followed in the robot's
/// frame (`m`'s speeds are in it, its heading error from the heading the
/// commands have turned to).
///
/// The trap of a tracking kernel is a policy that stands under small commands
/// because standing is paid nearly as well as walking. Guarded three ways: the
/// kernels are narrow (by default 0.1 m/s and 0.2 rad/s: standing under a 0.1 m/s
/// command earns exp(-1) = 0.37 of `velocity`, walking it 1); `progress` pays the
/// share of the command's speed made good along it, from the first shuffle, and
/// nothing to standing; and under a zero command `gait` and `clearance` are off,
/// so that standing still is what pays. `progress` is never below 0: every term
/// that can cost is bounded (the heading's by its leash), so that staying up
/// pays more than falling whatever the command.
pub fn command_reward(w: &JointWalkRewards, command: &Command, phase: f64, m: &Motion) -> Reward {
    let [cx, cy, cw] = command.parts();
    let c2 = cx * cx + cy * cy;
    // Progress the wrong way earns nothing rather than a cost: at -1 a step, a
    // walker told to go back that could only walk forward would pay 200-500 over
    // a command's 4-10 s, where `fall` costs 10.
    // The share of the command made good pays up to 1 at the command; with
    // `progress_tent` it falls off past it as it rose.
    let share = |r: f64| {
        let r = if w.progress_tent { r.min(2.0 - r) } else { r };
        r.clamp(0.0, 1.0) as f32
    };
    let progress = if c2.sqrt() >= STILL_M_S {
        share((m.forward_m_s * cx + m.lateral_m_s * cy) / c2)
    } else {
        0.0
    };
    let turn_progress = if cw.abs() >= STILL_RAD_S {
        share(m.yaw_rate_rad_s / cw)
    } else {
        0.0
    };
    let speed_error2 = ((m.forward_m_s - cx).powi(2) + (m.lateral_m_s - cy).powi(2))
        / (w.velocity_sigma_m_s * w.velocity_sigma_m_s);
    let turn_error2 = (m.yaw_rate_rad_s - cw).powi(2) / (w.turn_sigma_rad_s * w.turn_sigma_rad_s);
    let tracking = Reward::new()
        .with("progress", w.progress * progress)
        .with("velocity", w.velocity * (-speed_error2).exp() as f32)
        .with("lateral", -w.lateral * sq(m.lateral_m_s - cy))
        .with("yaw_rate", -w.yaw_rate * sq(m.yaw_rate_rad_s - cw))
        .with("turn", w.turn * (-turn_error2).exp() as f32)
        .with("turn_progress", w.turn_progress * turn_progress)
        .with("heading", -w.heading * sq(m.heading_error_rad));
    body_terms(tracking, w, phase, m, !command.is_still())
}

/// The terms on posture, the gait's rhythm, effort and falls, after `tracking`'s;
/// `gait` and `clearance` only when `stepping`.
fn body_terms(
    tracking: Reward,
    w: &JointWalkRewards,
    phase: f64,
    m: &Motion,
    stepping: bool,
) -> Reward {
    let swing = swing_foot(phase);
    let (sw, st) = (swing.index(), swing.other().index());
    let (gait, clearance) = if stepping {
        (
            (m.load[st] - m.load[sw]).clamp(-1.0, 1.0) as f32,
            (m.foot_rise_m[sw] / w.clearance_target_m).clamp(0.0, 1.0) as f32,
        )
    } else {
        (0.0, 0.0)
    };
    let terms = tracking
        .with("upright", -w.upright * sq(m.tilt_rad))
        .with("height", -w.height * sq(m.height_change_m))
        .with("gait", w.gait * gait)
        .with("clearance", w.clearance * clearance)
        .with("action_rate", -w.action_rate * m.action_change_sq as f32)
        .with("work", -w.work * m.work_j as f32)
        .with(
            "imitation",
            m.imitation_error_rad2.map_or(0.0, |e| {
                w.imitation * (-e / (w.imitation_sigma_rad * w.imitation_sigma_rad)).exp() as f32
            }),
        )
        .with("alive", if m.fell { 0.0 } else { w.alive });
    // legged_gym's `only_positive_rewards`: the floor at zero comes before the
    // fall's penalty, so that the fall still costs.
    let terms = if w.positive_only {
        let floor = (-terms.total()).max(0.0);
        terms.with("floor", floor)
    } else {
        terms
    };
    terms.with("fall", if m.fell { -w.fall } else { 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still() -> Motion {
        Motion {
            forward_m_s: 0.0,
            lateral_m_s: 0.0,
            yaw_rate_rad_s: 0.0,
            tilt_rad: 0.0,
            height_change_m: 0.0,
            foot_rise_m: [0.0; 2],
            load: [0.5; 2],
            work_j: 0.0,
            action_change_sq: 0.0,
            fell: false,
            imitation_error_rad2: None,
            heading_error_rad: 0.0,
        }
    }

    #[test]
    fn standing_still_earns_little_of_the_velocity_term() {
        let w = JointWalkRewards::default();
        let r = reward(&w, 0.2, 0.1, &still());
        assert!(r.term("velocity").unwrap() < 0.02, "{r:?}");
        let walking = Motion {
            forward_m_s: 0.2,
            ..still()
        };
        assert_eq!(
            reward(&w, 0.2, 0.1, &walking).term("velocity"),
            Some(w.velocity)
        );
        assert_eq!(reward(&w, 0.2, 0.1, &still()).term("progress"), Some(0.0));
        assert_eq!(
            reward(&w, 0.2, 0.1, &walking).term("progress"),
            Some(w.progress)
        );
        let shuffle = Motion {
            forward_m_s: 0.05,
            ..still()
        };
        let paid = reward(&w, 0.2, 0.1, &shuffle).term("progress").unwrap();
        assert_eq!(
            paid,
            0.25 * w.progress,
            "a quarter of the command, a quarter of the pay"
        );
    }

    #[test]
    fn the_swing_foot_is_paid_for_being_unloaded_and_lifted() {
        let w = JointWalkRewards::default();
        let left_swing = Motion {
            load: [0.0, 1.0],
            foot_rise_m: [0.03, 0.0],
            ..still()
        };
        let r = reward(&w, 0.2, 0.25, &left_swing);
        assert_eq!(r.term("gait"), Some(w.gait));
        assert_eq!(r.term("clearance"), Some(w.clearance));
        // The same feet in the other half of the cycle: the wrong foot is up.
        let r = reward(&w, 0.2, 0.75, &left_swing);
        assert_eq!(r.term("gait"), Some(-w.gait));
        assert_eq!(r.term("clearance"), Some(0.0));
    }

    #[test]
    fn following_the_reference_is_paid_and_straying_from_it_less() {
        let w = JointWalkRewards::default();
        assert_eq!(reward(&w, 0.2, 0.1, &still()).term("imitation"), Some(0.0));
        let on = Motion {
            imitation_error_rad2: Some(0.0),
            ..still()
        };
        assert_eq!(
            reward(&w, 0.2, 0.1, &on).term("imitation"),
            Some(w.imitation)
        );
        let off = Motion {
            imitation_error_rad2: Some(w.imitation_sigma_rad.powi(2)),
            ..still()
        };
        let paid = reward(&w, 0.2, 0.1, &off).term("imitation").unwrap();
        assert!(
            (paid - w.imitation * (-1.0f32).exp()).abs() < 1e-6,
            "{paid}"
        );
    }

    #[test]
    fn a_fall_pays_the_fall_term_and_no_alive_bonus() {
        let w = JointWalkRewards::default();
        let fell = Motion {
            fell: true,
            ..still()
        };
        let r = reward(&w, 0.2, 0.0, &fell);
        assert_eq!(r.term("fall"), Some(-w.fall));
        assert_eq!(r.term("alive"), Some(0.0));
    }

    #[test]
    fn the_command_walker_is_paid_for_following_and_not_for_standing_under_a_command() {
        let w = JointWalkRewards::default();
        let side = Command {
            vy_m_s: 0.08,
            ..Command::default()
        };
        let total = |m: &Motion, c: &Command| command_reward(&w, c, 0.25, m).total();
        let stepping_left = Motion {
            lateral_m_s: 0.08,
            ..still()
        };
        assert!(total(&stepping_left, &side) > total(&still(), &side) + 0.5);
        let r = command_reward(&w, &side, 0.25, &still());
        assert_eq!(r.term("progress"), Some(0.0), "standing makes no progress");
        assert!(r.term("velocity").unwrap() < 0.6 * w.velocity, "{r:?}");
        // Under a zero command standing is what pays: no stepping terms.
        let stand = Command::default();
        let r = command_reward(&w, &stand, 0.25, &still());
        assert_eq!(r.term("velocity"), Some(w.velocity));
        assert_eq!(
            (r.term("gait"), r.term("clearance")),
            (Some(0.0), Some(0.0))
        );
        // A turn in place: the turn kernel pays the commanded rate.
        let turn = Command {
            yaw_rate_rad_s: 0.5,
            ..Command::default()
        };
        let turning = Motion {
            yaw_rate_rad_s: 0.5,
            ..still()
        };
        let r = command_reward(&w, &turn, 0.25, &turning);
        assert_eq!(r.term("turn"), Some(w.turn));
        // `turn_progress` pays the share of the rate made good, the right way only.
        let w = JointWalkRewards {
            turn_progress: 1.0,
            ..w
        };
        let slow = Motion {
            yaw_rate_rad_s: 0.1,
            ..still()
        };
        let r = command_reward(&w, &turn, 0.25, &slow);
        assert!(
            (r.term("turn_progress").unwrap() - 0.2).abs() < 1e-6,
            "{r:?}"
        );
        let wrong_way = Motion {
            yaw_rate_rad_s: -0.3,
            ..still()
        };
        let r = command_reward(&w, &turn, 0.25, &wrong_way);
        assert_eq!(r.term("turn_progress"), Some(0.0));
        let r = command_reward(&w, &Command::default(), 0.25, &slow);
        assert_eq!(r.term("turn_progress"), Some(0.0), "no turn commanded");
        assert!(
            command_reward(&w, &turn, 0.25, &still())
                .term("turn")
                .unwrap()
                < 0.01
        );
        // Walking forward when told to go back earns no progress, and costs
        // nothing for it: a fall must not pay better.
        let back = Command {
            vx_m_s: -0.1,
            ..Command::default()
        };
        let forward = Motion {
            forward_m_s: 0.2,
            ..still()
        };
        assert_eq!(
            command_reward(&w, &back, 0.25, &forward).term("progress"),
            Some(0.0)
        );
        assert!(command_reward(&w, &back, 0.25, &forward).total() > 0.0);
    }

    #[test]
    fn positive_only_floors_a_step_at_zero_and_a_fall_still_costs() {
        // Standing under a walk and a turn it cannot follow: the yaw-rate and
        // heading costs outweigh `alive`, so without the floor ending the
        // episode pays.
        let mut w = JointWalkRewards {
            heading: 2.0,
            alive: 0.5,
            ..JointWalkRewards::default()
        };
        let turn = Command {
            vx_m_s: 0.3,
            yaw_rate_rad_s: 1.2,
            ..Command::default()
        };
        let behind = Motion {
            heading_error_rad: 0.5,
            ..still()
        };
        let unfloored = command_reward(&w, &turn, 0.25, &behind);
        assert!(unfloored.total() < -0.2, "{unfloored:?}");
        assert_eq!(unfloored.term("floor"), None);
        w.positive_only = true;
        let floored = command_reward(&w, &turn, 0.25, &behind);
        assert!(floored.total().abs() < 1e-6, "{floored:?}");
        assert!(floored.term("floor").unwrap() > 0.2);
        // A step that pays already is left alone.
        let turning = Motion {
            yaw_rate_rad_s: 1.2,
            ..still()
        };
        let paid = command_reward(&w, &turn, 0.25, &turning);
        assert_eq!(paid.term("floor"), Some(0.0));
        assert!(paid.total() > 0.0);
        // The fall's penalty comes after the floor.
        let fell = Motion {
            fell: true,
            ..behind
        };
        let r = command_reward(&w, &turn, 0.25, &fell);
        assert!((r.total() + w.fall).abs() < 1e-5, "{r:?}");
    }

    #[test]
    fn progress_tent_pays_the_command_best_and_twice_it_nothing() {
        let mut w = JointWalkRewards::default();
        let slow = Command {
            vx_m_s: 0.1,
            ..Command::default()
        };
        let at = |v: f64| Motion {
            forward_m_s: v,
            ..still()
        };
        let progress = |w: &JointWalkRewards, v: f64| {
            command_reward(w, &slow, 0.25, &at(v))
                .term("progress")
                .unwrap()
        };
        // Without it, walking at 1.5 times a slow command pays as much as walking it.
        assert_eq!(progress(&w, 0.15), progress(&w, 0.1));
        w.progress_tent = true;
        assert!((progress(&w, 0.1) - w.progress).abs() < 1e-6);
        assert!((progress(&w, 0.05) - 0.5 * w.progress).abs() < 1e-6);
        assert!((progress(&w, 0.15) - 0.5 * w.progress).abs() < 1e-6);
        assert_eq!(progress(&w, 0.2), 0.0);
        assert_eq!(progress(&w, 0.3), 0.0, "never below zero");
        // The turn's share the same way.
        w.turn_progress = 1.0;
        let turn = Command {
            yaw_rate_rad_s: 0.5,
            ..Command::default()
        };
        let turning = |rate: f64| Motion {
            yaw_rate_rad_s: rate,
            ..still()
        };
        let paid = |rate: f64| {
            command_reward(&w, &turn, 0.25, &turning(rate))
                .term("turn_progress")
                .unwrap()
        };
        assert!((paid(0.5) - 1.0).abs() < 1e-6);
        assert!((paid(0.75) - 0.5).abs() < 1e-6);
        assert_eq!(paid(1.0), 0.0);
    }
}
