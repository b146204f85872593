//! Fall detection for the levels: ground truth, or a learned classifier of what the
//! robot senses (the paper's fall module, section 4.2.2).

use gait_sim::Sensors;

/// A classifier of the paper's fall-module inputs: the 8 FSRs (newtons, left f1..f4
/// then right f1..f4) and TorsoAngleX, TorsoAngleY (radians).
pub trait FallClassifier: Send {
    /// Probability that the robot is standing (the paper's output: 1 standing, 0 fallen).
    fn p_standing(&self, features: &[f32; 10]) -> f32;
}

/// How a level decides that the robot has fallen.
pub enum FallDetection {
    /// The simulator's ground-truth rule (torso height and tilt; see the robot TOML).
    GroundTruth,
    /// A learned classifier; fallen when its output is below `threshold`.
    Learned {
        /// The classifier.
        classifier: Box<dyn FallClassifier>,
        /// Decision threshold on `p_standing` (0.5 by default).
        threshold: f32,
    },
}

impl std::fmt::Debug for FallDetection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallDetection::GroundTruth => f.write_str("GroundTruth"),
            FallDetection::Learned { threshold, .. } => {
                write!(f, "Learned {{ threshold: {threshold} }}")
            }
        }
    }
}

impl FallDetection {
    /// Whether the robot counts as fallen, given what it senses and the ground truth.
    /// Only the `GroundTruth` variant reads `truth_fell`.
    pub fn fallen(&self, sensors: &Sensors, truth_fell: bool) -> bool {
        match self {
            FallDetection::GroundTruth => truth_fell,
            FallDetection::Learned {
                classifier,
                threshold,
            } => classifier.p_standing(&fall_features(sensors)) < *threshold,
        }
    }
}

/// The fall module's 10 inputs from a sensor reading.
pub fn fall_features(s: &Sensors) -> [f32; 10] {
    let mut x = [0.0f32; 10];
    for (k, v) in s.fsr[0].0.iter().chain(s.fsr[1].0.iter()).enumerate() {
        x[k] = *v as f32;
    }
    x[8] = s.imu.angle_x as f32;
    x[9] = s.imu.angle_y as f32;
    x
}
