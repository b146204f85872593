//! A gait that holds the poses of a list in turn: a learned pose held, a cycle of
//! poses replayed.

use gait_robot::Joints;
use gait_sim::{Sensors, World};

use crate::eval::trials::Gait;
use crate::runner::error::Result;

/// Holds each pose of a list for one action time, in a cycle.
pub struct PoseSequence {
    name: String,
    poses: Vec<Joints<f64>>,
    dt_s: f64,
    next: usize,
    target: Option<gait_tasks::PoseTarget>,
}

impl PoseSequence {
    /// The gait `name` that holds each of `poses` (servo targets) for `dt_s` seconds,
    /// in turn, from the first.
    pub fn new(name: String, poses: Vec<Joints<f64>>, dt_s: f64) -> PoseSequence {
        PoseSequence {
            name,
            poses,
            dt_s,
            next: 0,
            target: None,
        }
    }

    /// The same gait, holding a pose whose target is `target` (drawn in replays).
    pub fn with_target(self, target: gait_tasks::PoseTarget) -> PoseSequence {
        PoseSequence {
            target: Some(target),
            ..self
        }
    }
}

impl Gait for PoseSequence {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn control_dt_s(&self) -> f64 {
        self.dt_s
    }
    fn start(&mut self, _world: &mut World) -> Result<()> {
        self.next = 0;
        Ok(())
    }
    fn tick(&mut self, world: &mut World, _sensors: &Sensors) -> Result<()> {
        world.set_targets_clamped(&self.poses[self.next % self.poses.len()]);
        self.next += 1;
        Ok(())
    }
    fn pose_target(&self) -> Option<gait_tasks::PoseTarget> {
        self.target
    }
}
