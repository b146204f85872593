//! Steps timed by the foot sensors, and the ground's height under each foot.
//!
//! A planned step assumes a flat floor and servos that follow their targets. On a
//! step up the swing foot meets the ground before the plan says; on a step down, or
//! with the servos lagging, after. The field's NAO walks end a step on the FSRs
//! rather than on the clock (B-Human and rUNSWift: the support change after half a
//! step; HULKs: the swing foot's load after 0.15 s; shared/SPEC.md). Here, in the
//! ZMP plan, whose weight moves to the new foot only in the next double support:
//!
//! - **Touch-down** is the swing foot carrying at least `load_share` of the load of
//!   both feet, once `earliest_share` of the swing has passed.
//! - **Early**: the plan jumps to the end of the swing (its time moves on by what
//!   was left of it), so the next step's double support, and with it the weight
//!   shift, begins now. What is left of the swing at that share is small: the swing
//!   foot's target then moves by at most the blend's remainder.
//! - **Late**: at the swing's planned end the plan's clock holds (at most
//!   `max_wait_s`) and the foot's target sinks at `sink_m_s` until it lands, so the
//!   weight does not move onto a foot still in the air.
//! - **Ground height** (`ground_from_legs`): at touch-down the joint encoders' leg
//!   kinematics, turned by the inertial unit's torso angles, give the height of the
//!   landed sole above the support sole. That foot's ground is then the support's
//!   plus that height; later targets of the foot stand on it, the next swing of the
//!   other foot aims at it (the best guess of the ground ahead is the ground under
//!   the support foot), and the torso rides their mean higher. It is measured
//!   halfway through the double support after the touch-down, both soles flat.
//!
//! # Limitations
//!
//! - The plan's ZMP and CoM stay in the plan's flat frame; only the timing and the
//!   feet's heights move.
//! - An early touch-down shortens the step's time, not its length: where the foot
//!   lands is where the plan put it.

use gait_robot::{Joints, LegJoints, Side};

use crate::kinematics::{LegAngles, LegGeometry, forward};
use crate::settings::TouchdownSettings;
use crate::stabilizer::Measured;

/// The state of the FSR timing over a walk.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepTimer {
    /// Plan ticks skipped by early touch-downs (+) and held for late ones (−).
    pub shift_ticks: i64,
    /// The last step whose touch-down was settled (landed, or waited out).
    settled: Option<usize>,
    /// Ticks the plan has held for the current step's late foot.
    waited: u64,
    /// Ground height under the left and right foot, metres (0: the start's floor).
    pub ground_m: [f64; 2],
    /// Touch-downs seen early, late (waited for) and never (waited out).
    pub counts: TouchdownCounts,
    /// The foot that landed and whose ground is still to be measured.
    pub pending: Option<Side>,
}

/// How the steps landed, for logging.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TouchdownCounts {
    /// Steps whose foot landed before the plan's touch-down.
    pub early: u32,
    /// Steps whose foot landed after it (the plan held).
    pub late: u32,
    /// Steps whose foot had not landed when the wait ran out.
    pub missed: u32,
}

/// The swing under way, as [`crate::footstep::FootstepPlan::swing_at`] gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swing {
    /// Index of the step.
    pub step: usize,
    /// The swing foot.
    pub foot: Side,
    /// Share of the swing done (0 at lift-off, 1 at the planned touch-down).
    pub share: f64,
    /// Length of the swing (the single support), seconds.
    pub duration_s: f64,
}

/// What the timer decides for this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// Nothing to change.
    OnTime,
    /// The foot landed: the plan moves on by this many ticks (0 when on the tick).
    Landed(i64),
    /// The foot is late: hold the plan's clock this tick.
    Hold,
}

/// Whether the swing foot carries `load_share` of the feet's load.
pub fn landed(measured: &Measured, foot: Side, load_share: f64) -> bool {
    let load = |k: usize| measured.feet[k].map_or(0.0, |p| p.force_n.max(0.0));
    let total = load(0) + load(1);
    total > 0.0 && load(foot.index()) >= load_share * total
}

/// The height of the `foot`'s sole above the other's, in the world, metres: both
/// legs' forward kinematics from the encoders, turned by the torso's roll and pitch.
pub fn sole_height_above_other(
    geom: &LegGeometry,
    legs: &[LegJoints; 2],
    joints: &Joints<f64>,
    measured: &Measured,
    foot: Side,
) -> f64 {
    let sole = |s: Side| forward(geom, s, &LegAngles::from_joints(joints, &legs[s.index()]));
    let (a, b) = (sole(foot).position, sole(foot.other()).position);
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    // World z of a torso-frame vector under roll x then pitch y (forward positive:
    // a foot ahead of the other is lower when the torso leans forward).
    let (sr, cr) = measured.torso_angle_x.sin_cos();
    let (sp, cp) = measured.torso_angle_y.sin_cos();
    -sp * d[0] + cp * sr * d[1] + cp * cr * d[2]
}

impl StepTimer {
    /// This tick's timing of the swing under way (`None`: no swing now), given the
    /// measured loads; `dt_s` is the control tick.
    pub fn time(
        &mut self,
        settings: &TouchdownSettings,
        swing: Option<Swing>,
        measured: &Measured,
        dt_s: f64,
    ) -> Timing {
        let Some(sw) = swing.filter(|sw| sw.share >= settings.earliest_share) else {
            return Timing::OnTime;
        };
        if self.settled.is_some_and(|i| i >= sw.step) {
            return Timing::OnTime;
        }
        let rest = ((1.0 - sw.share) * sw.duration_s / dt_s).round().max(0.0) as i64;
        if landed(measured, sw.foot, settings.load_share) {
            if self.waited > 0 {
                self.counts.late += 1;
            } else if rest > 1 {
                self.counts.early += 1;
            }
            self.settle(sw.step);
            return Timing::Landed(rest);
        }
        // The next tick would end the swing without a touch-down: wait for it.
        if rest <= 1 {
            if (self.waited as f64) * dt_s < settings.max_wait_s - 1e-9 {
                self.waited += 1;
                return Timing::Hold;
            }
            self.counts.missed += 1;
            self.settle(sw.step);
        }
        Timing::OnTime
    }

    /// A new plan: its clock starts unshifted and no step is settled; the ground
    /// stays where the feet found it.
    pub fn restart(&mut self) {
        self.shift_ticks = 0;
        self.settled = None;
        self.waited = 0;
    }

    fn settle(&mut self, step: usize) {
        self.settled = Some(step);
        self.waited = 0;
    }

    /// How far the late foot's target has sunk below its ground, metres.
    pub fn sink_m(&self, settings: &TouchdownSettings, dt_s: f64) -> f64 {
        settings.sink_m_s * self.waited as f64 * dt_s
    }

    /// Records the ground under `foot` after its touch-down: the other foot's
    /// ground plus the measured height of the landed sole above it, at most
    /// `max_ground_m` either way. Only the feet's difference reaches the legs (the
    /// torso rides at their mean), so a small bias of the measurement that adds up
    /// step by step lifts or lowers the whole walk, not one leg.
    pub fn set_ground(&mut self, settings: &TouchdownSettings, foot: Side, height_above: f64) {
        let other = self.ground_m[foot.other().index()];
        let m = settings.max_ground_m;
        self.ground_m[foot.index()] = other + height_above.clamp(-m, m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stabilizer::FootPressure;

    fn loads(left: f64, right: f64) -> Measured {
        let foot = |f: f64| {
            (f > 0.0).then_some(FootPressure {
                cop: [0.0; 2],
                force_n: f,
            })
        };
        Measured {
            feet: [foot(left), foot(right)],
            ..Measured::default()
        }
    }

    fn settings() -> TouchdownSettings {
        TouchdownSettings {
            enabled: true,
            ..TouchdownSettings::default()
        }
    }

    fn swing(share: f64) -> Option<Swing> {
        Some(Swing {
            step: 3,
            foot: Side::Right,
            share,
            duration_s: 0.3,
        })
    }

    #[test]
    fn an_early_load_ends_the_swing_and_counts_once() {
        let mut t = StepTimer::default();
        let s = settings();
        // Before the earliest share a load is ignored (a stumble, not a landing).
        assert_eq!(
            t.time(&s, swing(0.2), &loads(20.0, 20.0), 0.01),
            Timing::OnTime
        );
        // At 0.8 of a 0.3 s swing, 0.06 s (6 ticks) were left.
        assert_eq!(
            t.time(&s, swing(0.8), &loads(40.0, 10.0), 0.01),
            Timing::Landed(6)
        );
        assert_eq!(
            t.time(&s, swing(0.9), &loads(40.0, 10.0), 0.01),
            Timing::OnTime
        );
        assert_eq!(t.counts.early, 1);
    }

    #[test]
    fn a_late_foot_holds_the_plan_until_it_lands_or_the_wait_runs_out() {
        let mut t = StepTimer::default();
        let s = TouchdownSettings {
            max_wait_s: 0.03,
            ..settings()
        };
        let air = loads(50.0, 0.0);
        assert_eq!(t.time(&s, swing(0.5), &air, 0.01), Timing::OnTime);
        let last = swing(1.0 - 0.01 / 0.3);
        assert_eq!(t.time(&s, last, &air, 0.01), Timing::Hold);
        assert_eq!(t.time(&s, last, &air, 0.01), Timing::Hold);
        assert!((t.sink_m(&s, 0.01) - 2.0 * 0.01 * s.sink_m_s).abs() < 1e-15);
        // The held tick's remainder is the one tick to the swing's end.
        assert_eq!(
            t.time(&s, last, &loads(40.0, 10.0), 0.01),
            Timing::Landed(1)
        );
        assert_eq!(t.counts.late, 1);
        // The next step waits at most 3 ticks, then goes on without a landing.
        let next = Some(Swing {
            step: 4,
            ..last.unwrap()
        });
        for _ in 0..3 {
            assert_eq!(t.time(&s, next, &air, 0.01), Timing::Hold);
        }
        assert_eq!(t.time(&s, next, &air, 0.01), Timing::OnTime);
        assert_eq!(t.counts.missed, 1);
    }

    #[test]
    fn the_ground_is_the_supports_plus_the_measured_height() {
        let mut t = StepTimer::default();
        let s = settings();
        t.set_ground(&s, Side::Right, 0.01);
        t.set_ground(&s, Side::Left, -0.002);
        assert!((t.ground_m[0] - 0.008).abs() < 1e-15 && t.ground_m[1] == 0.01);
        t.set_ground(&s, Side::Right, 1.0);
        assert_eq!(t.ground_m[1], 0.008 + s.max_ground_m);
    }
}
