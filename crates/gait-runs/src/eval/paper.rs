//! The paper's published numbers, in one place: Tables 2, 3 and 4 of Calvo et al.,
//! "Learning an Efficient Gait Cycle of a Biped Robot Based on Reinforcement Learning
//! and Artificial Neural Networks", Appl. Sci. 9(3), 502, 2019.

use serde::{Deserialize, Serialize};

/// A line of Table 2: a joint of each side and its angle in pose 1, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table2Row {
    /// The left-hand joint (NAOqi name).
    pub left: &'static str,
    /// Its angle, degrees.
    pub left_deg: f64,
    /// The right-hand joint.
    pub right: &'static str,
    /// Its angle, degrees.
    pub right_deg: f64,
}

const fn t2(left: &'static str, left_deg: f64, right: &'static str, right_deg: f64) -> Table2Row {
    Table2Row {
        left,
        left_deg,
        right,
        right_deg,
    }
}

/// Table 2: the angles of pose 1, degrees.
pub const TABLE_2: [Table2Row; 12] = [
    t2("HeadPitch", 0.0, "HeadYaw", 0.0),
    t2("LShoulderPitch", 105.20, "RShoulderPitch", 105.08),
    t2("LShoulderRoll", 15.69, "RShoulderRoll", -15.31),
    t2("LElbowYaw", -85.87, "RElbowYaw", 85.85),
    t2("LElbowRoll", -29.59, "RElbowRoll", 29.72),
    t2("LWristYaw", 0.00, "RWristYaw", 0.00),
    t2("LHipYawPitch", 0.00, "RHipYawPitch", 0.00),
    t2("LHipRoll", 2.87, "RHipRoll", 2.87),
    t2("LHipPitch", -18.51, "RHipPitch", -18.51),
    t2("LKneePitch", 48.04, "RKneePitch", 48.04),
    t2("LAnklePitch", -29.53, "RAnklePitch", -29.53),
    t2("LAnkleRoll", -6.33, "RAnkleRoll", -6.33),
];

/// A row of Table 3: what the Q-network learned at one action time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table3Row {
    /// The action time, seconds.
    pub action_time_s: f64,
    /// The list of poses of the walk.
    pub poses: &'static str,
    /// The time to cover 8 cm, seconds.
    pub time_s: f64,
    /// The speed, cm/s.
    pub speed_cm_s: f64,
}

const fn t3(action_time_s: f64, poses: &'static str, time_s: f64, speed_cm_s: f64) -> Table3Row {
    Table3Row {
        action_time_s,
        poses,
        time_s,
        speed_cm_s,
    }
}

/// Table 3: the learned walks (8 cm by the sonars).
pub const TABLE_3: [Table3Row; 4] = [
    t3(0.10, "10, 1, 3, 4, 7, 7, 8, 12", 1.621, 4.93),
    t3(0.15, "1, 3, 4, 7, 12", 1.520, 5.26),
    t3(0.20, "1, 3, 4, 7, 12", 2.200, 3.63),
    t3(0.25, "1, 4, 7, 12", 2.015, 3.97),
];

/// The row of Table 3 at an action time, if the paper has one.
pub fn table_3(action_time_s: f64) -> Option<&'static Table3Row> {
    TABLE_3
        .iter()
        .find(|r| (r.action_time_s - action_time_s).abs() < 1e-9)
}

/// The paper's iterations to converge at level 2 (section 4.4).
pub const TABLE_3_ITERATIONS: &str = "2500-2800";

/// One row of the paper's Table 4 (NAOqi's built-in walk on the real NAO).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperRow {
    /// Distance covered, cm.
    pub distance_cm: f64,
    /// Time to cover it, seconds.
    pub time_s: f64,
    /// Speed, cm/s.
    pub speed_cm_s: f64,
    /// Falls in 10 trials of 5 s, where the paper gives them.
    pub falls_in_10: Option<u32>,
}

impl PaperRow {
    /// The row as one line: "8 cm in 1.30 s, 6.153 cm/s, 3/10 falls".
    pub fn describe(&self) -> String {
        let falls = self
            .falls_in_10
            .map_or(String::new(), |f| format!(", {f}/10 falls"));
        format!(
            "{} cm in {:.2} s, {} cm/s{falls}",
            self.distance_cm, self.time_s, self.speed_cm_s
        )
    }
}

/// Table 4 for a mode (`normal`, `fast`).
///
/// ```
/// let fast = gait_runs::paper::table_4("fast").unwrap();
/// assert_eq!(fast.describe(), "8 cm in 1.30 s, 6.153 cm/s, 3/10 falls");
/// assert_eq!(gait_runs::paper::table_4("normal").unwrap().describe(), "8 cm in 2.04 s, 3.92 cm/s");
/// ```
pub fn table_4(mode: &str) -> Option<PaperRow> {
    match mode {
        "normal" => Some(PaperRow {
            distance_cm: 8.0,
            time_s: 2.04,
            speed_cm_s: 3.92,
            falls_in_10: None,
        }),
        "fast" => Some(PaperRow {
            distance_cm: 8.0,
            time_s: 1.30,
            speed_cm_s: 6.153,
            falls_in_10: Some(3),
        }),
        _ => None,
    }
}
