//! The command walker as the level-3 task's activities: `task learn goto
//! --activities DIR` with DIR a command walker's run acts through one policy, each
//! of the task's actions holding the command of its move
//! ([`crate::levels::command_walker::MOVES`]: walk forward at 0.25 m/s, back at 0.1,
//! step sideways at 0.08, turn at 0.5 rad/s), so that the learned task's outputs are
//! commands.
//!
//! The six moves share one walker: a change of move changes the command it holds
//! and nothing else (its phase clock, its last action and its heading run on, as
//! under `eval walker:DIR --command` changed in a trial), and only a new episode
//! (the world's clock gone back) starts it afresh.

use std::path::Path;
use std::sync::{Arc, Mutex, PoisonError};

use gait_robot::{Joints, RobotModel};
use gait_sim::{Sensors, World};
use gait_tasks::{Activity, Walker, WalkerError};

use crate::eval::trials::Gait;
use crate::levels::command_walker::move_of;
use crate::levels::joint_walker::{JointWalkerGait, joint_walker_dir};
use crate::runner::error::{Result, RunError};

/// The walker the moves share, and the world time of its last tick in this episode.
struct Shared {
    gait: JointWalkerGait,
    last_tick_s: Option<f64>,
}

/// One move of a shared command walker: the walker holding the move's command.
pub struct CommandMove {
    shared: Arc<Mutex<Shared>>,
    command: [f64; 3],
    control_dt_s: f64,
    start_posture: Option<Joints<f64>>,
}

/// Whether `dir` is a command walker's run (a `walk continuous` run with commands).
pub fn is_command_walker(dir: &Path) -> bool {
    joint_walker_dir(dir).is_some()
}

/// The moves of `activities` over the command walker of `dir` on `robot`, in order;
/// an activity a command walker does not do is refused by name.
pub fn command_moves(
    dir: &Path,
    activities: &[Activity],
    robot: &RobotModel,
) -> Result<Vec<CommandMove>> {
    let gait = JointWalkerGait::load(dir, robot)?.command_walker("`task learn goto`")?;
    let control_dt_s = Gait::control_dt_s(&gait);
    let start_posture = Gait::start_posture(&gait);
    let shared = Arc::new(Mutex::new(Shared {
        gait,
        last_tick_s: None,
    }));
    activities
        .iter()
        .map(|&a| {
            let (command, _) = move_of(a).ok_or_else(|| {
                RunError::argument(
                    "goto.activities",
                    a.name(),
                    format!(
                        "is no move of the command walker in {}: it walks and turns only",
                        dir.display()
                    ),
                )
            })?;
            Ok(CommandMove {
                shared: Arc::clone(&shared),
                command,
                control_dt_s,
                start_posture,
            })
        })
        .collect()
}

fn walker_error(e: RunError) -> WalkerError {
    Box::new(e)
}

impl CommandMove {
    fn shared(&self) -> std::sync::MutexGuard<'_, Shared> {
        self.shared.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl Walker for CommandMove {
    fn control_dt_s(&self) -> f64 {
        self.control_dt_s
    }

    fn start_posture(&self) -> Option<Joints<f64>> {
        self.start_posture
    }

    /// The shared walker keeps its own heading from the episode's start: the
    /// commanded heading its yaw rates have turned, on the inertial unit's leash.
    fn set_heading_offset(&mut self, _yaw_rad: f64) {}

    fn start(&mut self, world: &mut World) -> std::result::Result<(), WalkerError> {
        let command = self.command;
        let mut shared = self.shared();
        let now = world.time();
        let new_episode = shared.last_tick_s.is_none_or(|t| now < t);
        if new_episode {
            shared.gait.start(world).map_err(walker_error)?;
            shared.last_tick_s = Some(now);
        }
        shared.gait.set_command(command).map_err(walker_error)
    }

    fn tick(
        &mut self,
        world: &mut World,
        sensors: &Sensors,
    ) -> std::result::Result<(), WalkerError> {
        let mut shared = self.shared();
        shared.gait.tick(world, sensors).map_err(walker_error)?;
        shared.last_tick_s = Some(world.time());
        Ok(())
    }

    fn between_ticks(
        &mut self,
        world: &mut World,
        sensors: &Sensors,
    ) -> std::result::Result<(), WalkerError> {
        let mut shared = self.shared();
        shared
            .gait
            .between_ticks(world, sensors)
            .map_err(walker_error)
    }
}
