//! The `goto` task's settings (the preset's `[goto]`): its activities and options, the
//! markers it draws, when it stops, its rewards, and the budget its level learns in.

use gait_sim::StancePoint;
use serde::{Deserialize, Serialize};

use crate::Activity;
use crate::error::{TaskError, invalid};

/// Settings of the `goto` task (the preset's `[goto]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GotoConfig {
    /// The activities the task acts with, in action order (each a folder of
    /// `--activities DIR`). Default the six that move ([`Activity::moves`]: the walks and the turns).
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
            activities: Activity::moves(),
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

impl GotoConfig {
    /// Checks every setting; the error names the field (`goto.option_s`) and value.
    pub fn validate(&self) -> Result<(), TaskError> {
        let bad = |field: &str, value: String, rule: &str| {
            Err(invalid(format!("goto.{field}"), value, rule))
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
