//! The footstep plan of a straight walk and the ZMP reference it implies.
//!
//! Timeline (plan time, seconds): a start double support; then `n` steps of one
//! period each, a step being a double support (the ZMP moves from the old support
//! foot to the new one along the minimum-jerk blend of [`crate::swing::blend`], whose
//! smooth corners the cart-table can follow closely) and a single support (the ZMP rests under the
//! support foot while the other foot swings); then an end double support in which the
//! ZMP goes back to the middle of the feet during the first double-support time and
//! rests there. The right foot swings first. Each advancing step lands `step_length`
//! ahead of the support foot (NAOqi's meaning of `StepX`), the last advancing step is
//! shortened to end exactly on the distance, and a closing step brings the other
//! foot alongside.

use crate::path::{PathSegment, Velocity};
use crate::settings::WalkSettings;
use crate::swing::SwingProfile;
use gait_robot::Side;

/// Where a foot rests: the ankle projected on the floor and its yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPlace {
    /// Forward position, metres (world frame).
    pub x: f64,
    /// Lateral position, metres (world frame, left positive).
    pub y: f64,
    /// Yaw, radians.
    pub yaw: f64,
}

/// One step: which foot swings, from where to where, and when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footstep {
    /// The swing foot.
    pub foot: Side,
    /// Where it lifts off.
    pub from: FootPlace,
    /// Where it lands.
    pub to: FootPlace,
    /// Start of the step (start of its double support), plan time, seconds.
    pub start_s: f64,
}

/// The state of one foot at a given time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootState {
    /// Ankle projection and yaw.
    pub place: FootPlace,
    /// Height of the sole above the floor, metres.
    pub height_m: f64,
    /// True while the foot is in the air.
    pub swinging: bool,
}

/// A straight walk, planned in full before it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct FootstepPlan {
    /// The steps in time order.
    pub steps: Vec<Footstep>,
    /// Left and right foot before the first step.
    pub start: [FootPlace; 2],
    period: f64,
    double_support: f64,
    start_ds: f64,
    end_ds: f64,
    zmp_offset_x: f64,
    step_height: f64,
    step_length: f64,
    profile: SwingProfile,
    /// For a walk by velocity: the path its feet follow.
    path: Option<OmniPath>,
}

/// The path of a walk by velocity: what was commanded and what the feet now follow.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OmniPath {
    /// The commanded path (never changed).
    commanded: PathSegment,
    /// The path the remaining steps follow (the commanded one, turned by feedback).
    current: PathSegment,
    /// Half the foot separation, metres.
    half: f64,
    /// The steps that follow the path; the one after them is the closing step.
    advancing: usize,
    /// The foot that steps first.
    first: Side,
}

fn index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

impl FootstepPlan {
    /// Walks `distance_m` straight ahead (along +x) from the feet `start` (left, right).
    /// `distance_m` = 0 gives a plan with no step.
    pub fn straight(
        settings: &WalkSettings,
        start: [FootPlace; 2],
        distance_m: f64,
    ) -> FootstepPlan {
        let s = settings.step_length_m;
        let x0 = 0.5 * (start[0].x + start[1].x);
        let half = 0.5 * settings.foot_separation_m;
        let advancing = if distance_m > 0.0 {
            (distance_m / s - 1e-9).ceil() as usize
        } else {
            0
        };
        let mut feet = start;
        let mut steps = Vec::new();
        let mut push = |foot: Side, x: f64, feet: &mut [FootPlace; 2]| {
            let y = if foot == Side::Left { half } else { -half };
            let to = FootPlace { x, y, yaw: 0.0 };
            let k = steps.len() as f64;
            let start_s = settings.start_double_support_s + k * settings.step_period_s;
            steps.push(Footstep {
                foot,
                from: feet[index(foot)],
                to,
                start_s,
            });
            feet[index(foot)] = to;
        };
        let mut foot = Side::Right;
        for k in 1..=advancing {
            push(foot, x0 + (k as f64 * s).min(distance_m), &mut feet);
            foot = if foot == Side::Right {
                Side::Left
            } else {
                Side::Right
            };
        }
        if advancing > 0 {
            push(foot, x0 + distance_m, &mut feet);
        }
        FootstepPlan {
            steps,
            start,
            period: settings.step_period_s,
            double_support: settings.double_support_ratio * settings.step_period_s,
            start_ds: settings.start_double_support_s,
            end_ds: settings.end_double_support_s,
            zmp_offset_x: settings.zmp_offset_x_m,
            step_height: settings.step_height_m,
            step_length: s,
            profile: settings.swing_profile,
            path: None,
        }
    }

    /// A walk by velocity from the feet `start` (left, right): as many steps as fit in
    /// `seconds` with the start and end double support (at least one step and the
    /// closing step), each foot landing where the path is at the end of its step, to
    /// its side by half the foot separation plus half the step's sideways share (so
    /// that the foot that leads sideways steps out and the other closes to the
    /// separation). The foot that leads sideways (or into the turn) steps first.
    /// `None` when not even one step and the closing step fit.
    pub fn omni(
        settings: &WalkSettings,
        start: [FootPlace; 2],
        velocity: Velocity,
        seconds: f64,
    ) -> Option<FootstepPlan> {
        let t = settings.step_period_s;
        let fit = ((seconds - settings.start_double_support_s - settings.end_double_support_s) / t
            + 1e-9)
            .floor();
        if fit.is_nan() || fit < 2.0 {
            return None;
        }
        let first =
            if velocity.left_m_s > 0.0 || (velocity.left_m_s == 0.0 && velocity.turn_rad_s > 0.0) {
                Side::Left
            } else {
                Side::Right
            };
        let yaw = 0.5 * (start[0].yaw + start[1].yaw);
        let pose = [
            0.5 * (start[0].x + start[1].x),
            0.5 * (start[0].y + start[1].y),
            yaw,
        ];
        let segment = PathSegment {
            t0_s: 0.0,
            pose,
            velocity,
        };
        let mut plan = FootstepPlan {
            steps: Vec::new(),
            start,
            period: t,
            double_support: settings.double_support_ratio * t,
            start_ds: settings.start_double_support_s,
            end_ds: settings.end_double_support_s,
            zmp_offset_x: settings.zmp_offset_x_m,
            step_height: settings.step_height_m,
            step_length: velocity.forward_m_s * t,
            profile: settings.swing_profile,
            path: Some(OmniPath {
                commanded: segment,
                current: segment,
                half: 0.5 * settings.foot_separation_m,
                advancing: fit as usize - 1,
                first,
            }),
        };
        plan.plan_steps_from(0);
        Some(plan)
    }

    /// (Re)plans steps `from..` of a walk by velocity along its current path.
    fn plan_steps_from(&mut self, from: usize) {
        let Some(path) = self.path else { return };
        let mut feet = self.feet_before(from.min(self.steps.len()));
        self.steps.truncate(from);
        let t = self.period;
        let extra = 0.5 * (path.current.velocity.left_m_s * t).abs();
        let lateral = |side: Side| match side {
            Side::Left => 1.0,
            Side::Right => -1.0,
        };
        let place = |pose: [f64; 3], offset: f64| {
            let (s, c) = pose[2].sin_cos();
            FootPlace {
                x: pose[0] - s * offset,
                y: pose[1] + c * offset,
                yaw: pose[2],
            }
        };
        let side_of = |k: usize| {
            if k.is_multiple_of(2) {
                path.first
            } else {
                path.first.other()
            }
        };
        for k in from..=path.advancing {
            let foot = side_of(k);
            let to = if k < path.advancing {
                let pose = path.current.at((k + 1) as f64 * t);
                place(pose, lateral(foot) * (path.half + extra))
            } else {
                // The closing step: beside the last foot at the separation.
                let pose = path.current.at(path.advancing as f64 * t);
                let last = lateral(foot.other()) * (path.half + extra);
                place(pose, last - lateral(foot.other()) * 2.0 * path.half)
            };
            self.steps.push(Footstep {
                foot,
                from: feet[index(foot)],
                to,
                start_s: self.start_ds + k as f64 * t,
            });
            feet[index(foot)] = to;
        }
    }

    /// Heading feedback for a walk by velocity, at plan time `t_s`: `yaw_to_world`
    /// (radians) is how far the world is turned from the plan's frame (the measured
    /// torso yaw minus the planned one). Compares the path's heading, in the world,
    /// with the commanded one and turns the path of step `from` on by `gain` of the
    /// difference, at most `max_turn_rad`; returns the turn (radians, 0 for a
    /// straight plan or past the last step).
    pub fn steer(
        &mut self,
        from: usize,
        t_s: f64,
        yaw_to_world: f64,
        gain: f64,
        max_turn_rad: f64,
    ) -> f64 {
        let Some(mut path) = self.path else {
            return 0.0;
        };
        if from > path.advancing || from >= self.steps.len() {
            return 0.0;
        }
        let tau = (t_s - self.start_ds).max(0.0);
        let now = path.current.at(tau);
        let error = now[2] + yaw_to_world - path.commanded.at(tau)[2];
        let turn = (-gain * error).clamp(-max_turn_rad, max_turn_rad);
        path.current = PathSegment {
            t0_s: tau,
            pose: [now[0], now[1], now[2] + turn],
            velocity: path.current.velocity,
        };
        self.path = Some(path);
        self.plan_steps_from(from);
        turn
    }

    /// Ends a walk by velocity early: the first step not begun at plan time `t_s`
    /// becomes the closing step, beside the last foot at the separation. Returns
    /// whether the plan changed (a straight plan, or one already closing, does not).
    pub fn stop(&mut self, t_s: f64) -> bool {
        let Some(mut path) = self.path else {
            return false;
        };
        let next = self.steps.iter().position(|st| st.start_s > t_s);
        match next {
            Some(i) if i >= 1 && i < path.advancing => {
                path.advancing = i;
                self.path = Some(path);
                self.plan_steps_from(i);
                true
            }
            _ => false,
        }
    }

    /// The index of the step that starts at or before plan time `t` and after all
    /// others that do (the step under way, or the last begun), if any has begun.
    pub fn step_begun(&self, t: f64) -> Option<usize> {
        self.steps.iter().rposition(|st| st.start_s <= t)
    }

    /// Total length of the plan, seconds.
    pub fn duration(&self) -> f64 {
        self.steps_end() + self.end_ds
    }

    fn steps_end(&self) -> f64 {
        self.start_ds + self.steps.len() as f64 * self.period
    }

    /// Distance the feet (and the body) travel, metres.
    pub fn distance(&self) -> f64 {
        let end = self.feet_after();
        0.5 * (end[0].x + end[1].x) - 0.5 * (self.start[0].x + self.start[1].x)
    }

    /// Steady speed while stepping, m/s: step length over step period.
    pub fn expected_speed(&self) -> f64 {
        self.step_length / self.period
    }

    /// Mean speed over the whole plan, start and end double support included, m/s
    /// (0 for a plan without steps).
    pub fn average_speed(&self) -> f64 {
        if self.steps.is_empty() {
            0.0
        } else {
            self.distance() / self.duration()
        }
    }

    /// Feet after the last step.
    pub fn feet_after(&self) -> [FootPlace; 2] {
        let mut feet = self.start;
        for st in &self.steps {
            feet[index(st.foot)] = st.to;
        }
        feet
    }

    /// The planned ZMP point under a resting foot: ahead of the ankle by the offset.
    fn zmp_point(&self, f: &FootPlace) -> [f64; 2] {
        [
            f.x + self.zmp_offset_x * f.yaw.cos(),
            f.y + self.zmp_offset_x * f.yaw.sin(),
        ]
    }

    fn middle(&self, feet: &[FootPlace; 2]) -> [f64; 2] {
        let (a, b) = (self.zmp_point(&feet[0]), self.zmp_point(&feet[1]));
        [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
    }

    /// The swing under way at plan time `t`, if a foot is in the air by the plan:
    /// its step, foot and share done ([`crate::touchdown`] times it).
    pub fn swing_at(&self, t: f64) -> Option<crate::touchdown::Swing> {
        let i = self.step_at(t)?;
        let st = &self.steps[i];
        let duration_s = self.period - self.double_support;
        let share = (t - st.start_s - self.double_support) / duration_s;
        (share > 0.0 && share < 1.0).then_some(crate::touchdown::Swing {
            step: i,
            foot: st.foot,
            share,
            duration_s,
        })
    }

    /// Share of the double support done at plan time `t` (0 at the step's start,
    /// 1 at lift-off), if a step's double support is under way.
    pub fn double_support_share(&self, t: f64) -> Option<f64> {
        let i = self.step_at(t)?;
        let share = (t - self.steps[i].start_s) / self.double_support;
        (share < 1.0).then_some(share)
    }

    /// Index of the step running at `t`, if any.
    fn step_at(&self, t: f64) -> Option<usize> {
        if t < self.start_ds || t >= self.steps_end() {
            return None;
        }
        Some((((t - self.start_ds) / self.period) as usize).min(self.steps.len() - 1))
    }

    /// Feet before step `i` (both resting).
    fn feet_before(&self, i: usize) -> [FootPlace; 2] {
        let mut feet = self.start;
        for st in &self.steps[..i] {
            feet[index(st.foot)] = st.to;
        }
        feet
    }

    /// The ZMP reference at plan time `t` (seconds), `[x, y]` metres.
    pub fn zmp_ref(&self, t: f64) -> [f64; 2] {
        let lerp = |a: [f64; 2], b: [f64; 2], s: f64| {
            let s = crate::swing::blend(s);
            [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]
        };
        if self.steps.is_empty() || t < self.start_ds {
            return self.middle(&self.start);
        }
        let Some(i) = self.step_at(t) else {
            let last = self.steps.last().expect("non-empty");
            let feet = self.feet_after();
            let support = self.zmp_point(&feet[1 - index(last.foot)]);
            return lerp(
                support,
                self.middle(&feet),
                (t - self.steps_end()) / self.double_support,
            );
        };
        let st = &self.steps[i];
        let feet = self.feet_before(i);
        let new = self.zmp_point(&feet[1 - index(st.foot)]);
        let old = if i == 0 {
            self.middle(&feet)
        } else {
            self.zmp_point(&feet[index(st.foot)])
        };
        lerp(old, new, (t - st.start_s) / self.double_support)
    }

    /// Both feet (left, right) at plan time `t`, seconds.
    pub fn feet_at(&self, t: f64) -> [FootState; 2] {
        let rest = |place| FootState {
            place,
            height_m: 0.0,
            swinging: false,
        };
        let Some(i) = self.step_at(t) else {
            let feet = if t < self.start_ds {
                self.start
            } else {
                self.feet_after()
            };
            return feet.map(rest);
        };
        let st = &self.steps[i];
        let mut out = self.feet_before(i).map(rest);
        let s = (t - st.start_s - self.double_support) / (self.period - self.double_support);
        if s > 0.0 {
            let (p, yaw) = self.profile.foot(&st.from, &st.to, self.step_height, s);
            out[index(st.foot)] = FootState {
                place: FootPlace {
                    x: p[0],
                    y: p[1],
                    yaw,
                },
                height_m: p[2],
                swinging: s < 1.0,
            };
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(distance: f64) -> FootstepPlan {
        let start = [
            FootPlace {
                x: 0.0,
                y: 0.05,
                yaw: 0.0,
            },
            FootPlace {
                x: 0.0,
                y: -0.05,
                yaw: 0.0,
            },
        ];
        // A fixed timing (0.6 s start, 0.5 s steps), so that the numbers below stay
        // readable whatever the presets become.
        let timing = WalkSettings {
            step_period_s: 0.5,
            start_double_support_s: 0.6,
            ..WalkSettings::normal()
        };
        FootstepPlan::straight(&timing, start, distance)
    }

    #[test]
    fn steps_alternate_land_step_length_ahead_and_close() {
        let p = plan(0.1);
        let x: Vec<f64> = p.steps.iter().map(|s| s.to.x).collect();
        // 0.04, 0.08, then the short 0.10, then the closing step to 0.10.
        assert_eq!(x, [0.04, 0.08, 0.1, 0.1]);
        let feet: Vec<Side> = p.steps.iter().map(|s| s.foot).collect();
        assert_eq!(feet, [Side::Right, Side::Left, Side::Right, Side::Left]);
        assert!(plan(0.0).steps.is_empty());
        assert_eq!(plan(0.0).average_speed(), 0.0);
        // 4 steps of 0.5 s between 0.6 s of double support at each end.
        assert!((p.average_speed() - 0.1 / 3.2).abs() < 1e-12);
    }

    #[test]
    fn zmp_rests_under_the_support_foot_and_never_jumps() {
        let p = plan(0.2);
        let ss = 0.6 + 0.5 / 3.0 + 0.1; // inside the first single support
        assert_eq!(p.zmp_ref(ss), [0.02, 0.05]); // left foot's FSR centre
        let mut t = -0.1;
        let mut last = p.zmp_ref(t);
        while t < p.duration() + 0.5 {
            t += 0.001;
            let z = p.zmp_ref(t);
            // The fastest planned shift, 0.1 m in 1/6 s with a minimum-jerk peak of
            // 1.875 times the mean, moves 1.125 mm per ms; a jump would be centimetres.
            assert!((z[0] - last[0]).hypot(z[1] - last[1]) < 2e-3, "jump at {t}");
            last = z;
        }
        assert!((last[0] - 0.22).abs() < 1e-12 && last[1].abs() < 1e-12);
    }

    #[test]
    fn swing_foot_goes_from_lift_off_to_touch_down_and_the_other_rests() {
        let p = plan(0.2);
        let st = p.steps[1];
        let (lift, land) = (st.start_s + 0.5 / 3.0, st.start_s + 0.5);
        let (a, b) = (p.feet_at(lift + 1e-9), p.feet_at(land - 1e-9));
        assert_eq!(st.foot, Side::Left);
        assert!((a[0].place.x - st.from.x).abs() < 1e-9 && (b[0].place.x - st.to.x).abs() < 1e-9);
        assert!(a[0].swinging && a[1].place == b[1].place && !a[1].swinging);
        let mid = p.feet_at(0.5 * (lift + land));
        assert!((mid[0].height_m - 0.02).abs() < 1e-12);
    }
}
