//! Odometry: how far the robot has walked, by its own account.
//!
//! Kinematic odometry from the stance foot, as legged robots do without a camera:
//! the foot that the force sensors say carries the load is taken to stand still, and
//! forward kinematics from the encoders and the inertial unit
//! ([`World::feet_from_torso`]) places the torso relative to it. When the load passes
//! to the other foot, that foot's position (from the same kinematics) becomes the new
//! anchor, so the estimate chains from step to step. No ground truth and no sonar
//! enter it, so it has no range limit; its error grows with foot slip and with the
//! inertial unit's yaw drift (none in simulation unless noise is asked for).
//!
//! Which point of the stance foot stands still is [`StancePoint`]: the ankle (the
//! default, as legged odometry often takes it), or the centre of pressure that the
//! foot's force sensors read, on the sole. A foot that twists on the floor as the
//! robot turns, or rolls onto its toe or its edge, turns about the point that carries
//! its load, not about its ankle: the ankle then moves, and an estimate anchored there
//! moves the wrong way with it.

use gait_robot::Side;
use serde::{Deserialize, Serialize};

use crate::{Sensors, World};

/// How much more load the other foot must carry before the stance passes to it: a
/// hysteresis, so that double support does not hand the anchor back and forth at
/// every reading.
const HANDOVER_RATIO: f64 = 1.5;

/// The point of the stance foot that odometry takes to stand still between two
/// readings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StancePoint {
    /// The ankle (the foot body's origin).
    #[default]
    Ankle,
    /// The centre of pressure of the foot's four force sensors, on the sole (eq. 1-2
    /// of the paper, placed in the foot by the sensors' layout and the foot's height),
    /// as the previous reading gave it; the ankle while the foot carries less than the
    /// robot's `fsr_min_contact_n`.
    Pressure,
}

impl StancePoint {
    /// Whether it is the ankle, the default (a setting left out of a run's TOML then).
    pub fn is_ankle(&self) -> bool {
        *self == StancePoint::Ankle
    }
}

/// The running estimate of the torso's position, metres, in a frame with the world's
/// axes and its origin where the torso was at the first update.
#[derive(Debug, Clone, Default)]
pub struct Odometry {
    point: StancePoint,
    /// With [`StancePoint::Pressure`]: the stance foot's orientation at the last update
    /// and the point of it that carried the load then, in its own frame.
    pivot: Option<([f64; 9], [f64; 3])>,
    state: Option<Anchor>,
    torso: [f64; 3],
    feet: [[f64; 3]; 2],
    /// The feet midpoint's forward position at the first update.
    first_feet_x: f64,
    /// The feet's positions at the first update.
    first_feet: [[f64; 3]; 2],
    steps: u32,
}

#[derive(Debug, Clone, Copy)]
struct Anchor {
    /// The stance foot.
    stance: Side,
    /// Its position in the odometry frame, metres.
    position: [f64; 3],
}

impl Odometry {
    /// An estimate that starts at the next update, the ankle of the stance foot
    /// standing still.
    pub fn new() -> Odometry {
        Odometry::default()
    }

    /// An estimate that starts at the next update, `point` of the stance foot standing
    /// still.
    pub fn about(point: StancePoint) -> Odometry {
        Odometry {
            point,
            ..Odometry::default()
        }
    }

    /// The point of the stance foot this estimate takes to stand still.
    pub fn stance_point(&self) -> StancePoint {
        self.point
    }

    /// Takes in one sensor reading `s` of `world` (the readings of one control tick).
    pub fn update(&mut self, world: &mut World, s: &Sensors) {
        let (feet, frames) = match self.point {
            StancePoint::Ankle => (world.feet_from_torso(s), None),
            StancePoint::Pressure => {
                let (feet, frames) = world.feet_frames_from_torso(s);
                (feet, Some(frames))
            }
        };
        // The stance foot turned about the point that carried its load: its ankle moved
        // by that point's offset turned from the last orientation to this one.
        if let (Some(frames), Some(a), Some((before, point))) =
            (frames, self.state.as_mut(), self.pivot)
        {
            let now = frames[a.stance.index()];
            a.position = add(a.position, sub(rotate(&before, point), rotate(&now, point)));
        }
        let load = [s.fsr[0].total(), s.fsr[1].total()];
        let heavier = if load[0] >= load[1] {
            Side::Left
        } else {
            Side::Right
        };
        let anchor = match self.state {
            None => Anchor {
                stance: heavier,
                position: feet[heavier.index()],
            },
            Some(a) => {
                let (now, other) = (a.stance.index(), 1 - a.stance.index());
                if load[other] > HANDOVER_RATIO * load[now] {
                    // The torso by the old stance foot, then the new one's place by it.
                    let torso = sub(a.position, feet[now]);
                    self.steps += 1;
                    Anchor {
                        stance: Side::BOTH[other],
                        position: add(torso, feet[other]),
                    }
                } else {
                    a
                }
            }
        };
        self.torso = sub(anchor.position, feet[anchor.stance.index()]);
        self.feet = feet.map(|f| add(self.torso, f));
        if self.state.is_none() {
            self.first_feet_x = (self.feet[0][0] + self.feet[1][0]) / 2.0;
            self.first_feet = self.feet;
        }
        self.state = Some(anchor);
        if let Some(frames) = frames {
            let k = anchor.stance.index();
            let robot = world.robot();
            self.pivot = s.zmp[k].map(|zmp| {
                let [x, y] = robot.fsr[k].paper_to_foot(zmp);
                (frames[k], [x, y, -robot.leg_geometry.foot_height])
            });
        }
    }

    /// The torso's position since the first update, metres (x forward at the start,
    /// y left, z up).
    pub fn torso_position(&self) -> [f64; 3] {
        self.torso
    }

    /// How far the torso has moved forward (along the start's x), metres.
    pub fn forward_m(&self) -> f64 {
        self.torso[0]
    }

    /// The two feet's positions (ankle frames, left then right), in the same frame.
    pub fn feet_position(&self) -> [[f64; 3]; 2] {
        self.feet
    }

    /// How far the midpoint of the two feet has moved forward since the first update,
    /// metres: what only steps change (leaning or bowing the torso moves the torso's
    /// estimate, not the feet).
    pub fn feet_forward_m(&self) -> f64 {
        (self.feet[0][0] + self.feet[1][0]) / 2.0 - self.first_feet_x
    }

    /// How far the midpoint of the two feet has moved since the first update, metres,
    /// `[forward, left]` along the start's axes: a walk backward or a side step reads
    /// its progress here.
    pub fn feet_moved_m(&self) -> [f64; 2] {
        let mid = |f: &[[f64; 3]; 2], k: usize| (f[0][k] + f[1][k]) / 2.0;
        [
            self.feet_forward_m(),
            mid(&self.feet, 1) - mid(&self.first_feet, 1),
        ]
    }

    /// The farthest either foot has moved over the floor from where it stood at the
    /// first update, metres (horizontal): how far a turn in place has drifted.
    pub fn feet_drift_m(&self) -> f64 {
        self.each_foot_moved_m()
            .iter()
            .map(|d| d[0].hypot(d[1]))
            .fold(0.0, f64::max)
    }

    /// How far each foot (left, right) has moved over the floor from where it stood
    /// at the first update, metres, `[x, y]` along the odometry frame's axes (the
    /// world's); zero before the first update.
    pub fn each_foot_moved_m(&self) -> [[f64; 2]; 2] {
        std::array::from_fn(|k| {
            let (now, then) = (self.feet[k], self.first_feet[k]);
            [now[0] - then[0], now[1] - then[1]]
        })
    }

    /// How often the stance has passed from one foot to the other.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The foot the estimate stands on now, if it has begun.
    pub fn stance(&self) -> Option<Side> {
        self.state.map(|a| a.stance)
    }
}

/// `m` (a rotation matrix, row-major) times `v`.
fn rotate(m: &[f64; 9], v: [f64; 3]) -> [f64; 3] {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    ]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
