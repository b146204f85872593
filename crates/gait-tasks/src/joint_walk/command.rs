//! Velocity commands for the command walker (`NaoCommandWalk-v1`): a forward
//! speed, a sideways speed and a yaw rate in the robot's frame, drawn when an
//! episode begins and again at drawn intervals within it, zero (standing still)
//! among them.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::config::within;
use crate::TaskError;
use crate::error::invalid;

/// A velocity command in the robot's frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Command {
    /// Forward speed, m/s.
    pub vx_m_s: f64,
    /// Sideways speed, m/s (positive: to the left).
    pub vy_m_s: f64,
    /// Yaw rate, rad/s (positive: turning left).
    pub yaw_rate_rad_s: f64,
}

/// Below this size a linear command counts as none, m/s: no speed to progress
/// along.
pub const STILL_M_S: f64 = 0.02;

/// Below this size a yaw-rate command counts as none, rad/s.
pub const STILL_RAD_S: f64 = 0.05;

impl Command {
    /// Whether the command asks the robot to stand (each part below its
    /// [`STILL_M_S`] or [`STILL_RAD_S`]).
    pub fn is_still(&self) -> bool {
        self.vx_m_s.hypot(self.vy_m_s) < STILL_M_S && self.yaw_rate_rad_s.abs() < STILL_RAD_S
    }

    /// Checks each part: speeds within [-1, 1] m/s, the yaw rate within [-2, 2]
    /// rad/s; the error names the part and its value.
    pub fn validate(&self) -> Result<(), TaskError> {
        within("held_command.vx_m_s", self.vx_m_s, -1.0, 1.0, "m/s")?;
        within("held_command.vy_m_s", self.vy_m_s, -1.0, 1.0, "m/s")?;
        let wz = self.yaw_rate_rad_s;
        within("held_command.yaw_rate_rad_s", wz, -2.0, 2.0, "rad/s")
    }

    /// The three parts in the observation's order.
    pub fn parts(&self) -> [f64; 3] {
        [self.vx_m_s, self.vy_m_s, self.yaw_rate_rad_s]
    }
}

/// How commands are drawn (`[joint_walk.task.commands]`). A draw is zero with
/// probability `still_share`, one part only (forward, sideways or turning, each
/// as likely; what an activity asks) with `single_share`, else all three.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommandSampling {
    /// Forward speeds drawn uniformly in `[low, high]`, m/s. Within [-1, 1].
    /// Default [-0.1, 0.25] (the command walker's target range).
    pub vx_range_m_s: [f64; 2],
    /// Sideways speeds, m/s. Within [-1, 1]. Default [-0.08, 0.08].
    pub vy_range_m_s: [f64; 2],
    /// Yaw rates, rad/s. Within [-2, 2]. Default [-1, 1].
    pub yaw_rate_range_rad_s: [f64; 2],
    /// The share of zero commands. Within [0, 1]. Default 0.1.
    pub still_share: f64,
    /// The share of commands with one part only. Within [0, 1], at most 1 with
    /// `still_share`. Default 0.5.
    pub single_share: f64,
    /// Seconds a command holds before the next is drawn, drawn uniformly in
    /// `[low, high]`. Within [0.5, 600]. Default [4, 10].
    pub hold_s: [f64; 2],
}

impl Default for CommandSampling {
    fn default() -> Self {
        CommandSampling {
            vx_range_m_s: [-0.1, 0.25],
            vy_range_m_s: [-0.08, 0.08],
            yaw_rate_range_rad_s: [-1.0, 1.0],
            still_share: 0.1,
            single_share: 0.5,
            hold_s: [4.0, 10.0],
        }
    }
}

/// `Err` naming `field` unless `[low, high]` is ordered within `[min, max]`.
fn range(field: &str, [low, high]: [f64; 2], min: f64, max: f64) -> Result<(), TaskError> {
    let ok = low.is_finite() && high.is_finite() && min <= low && low <= high && high <= max;
    if ok {
        Ok(())
    } else {
        Err(invalid(
            format!("joint_walk.commands.{field}"),
            format!("[{low}, {high}]"),
            format!("must be [low, high] with {min} <= low <= high <= {max}"),
        ))
    }
}

impl CommandSampling {
    /// Checks every field; the error names the field and its value.
    pub fn validate(&self) -> Result<(), TaskError> {
        range("vx_range_m_s", self.vx_range_m_s, -1.0, 1.0)?;
        range("vy_range_m_s", self.vy_range_m_s, -1.0, 1.0)?;
        range("yaw_rate_range_rad_s", self.yaw_rate_range_rad_s, -2.0, 2.0)?;
        range("hold_s", self.hold_s, 0.5, 600.0)?;
        within("commands.still_share", self.still_share, 0.0, 1.0, "")?;
        within("commands.single_share", self.single_share, 0.0, 1.0, "")?;
        if self.still_share + self.single_share > 1.0 {
            return Err(invalid(
                "joint_walk.commands.single_share",
                self.single_share,
                format!("with still_share = {} the shares pass 1", self.still_share),
            ));
        }
        Ok(())
    }

    /// The `k`-th command of the episode seeded by `seed`, and how long it holds,
    /// seconds; from a stream of its own.
    pub fn draw(&self, seed: u64, k: u64) -> (Command, f64) {
        let stream = gait_env::derive_seed_indexed(seed, "command", k);
        let mut rng = gait_env::derive_rng(stream, "command");
        let mut part = |[low, high]: [f64; 2]| rng.random_range(low..=high);
        let (vx, vy, wz) = (
            part(self.vx_range_m_s),
            part(self.vy_range_m_s),
            part(self.yaw_rate_range_rad_s),
        );
        let kind: f64 = rng.random();
        let hold = rng.random_range(self.hold_s[0]..=self.hold_s[1]);
        let command = if kind < self.still_share {
            Command::default()
        } else if kind < self.still_share + self.single_share {
            match rng.random_range(0..3) {
                0 => Command {
                    vx_m_s: vx,
                    ..Command::default()
                },
                1 => Command {
                    vy_m_s: vy,
                    ..Command::default()
                },
                _ => Command {
                    yaw_rate_rad_s: wz,
                    ..Command::default()
                },
            }
        } else {
            Command {
                vx_m_s: vx,
                vy_m_s: vy,
                yaw_rate_rad_s: wz,
            }
        };
        (command, hold)
    }
}

/// How far the heading the commands have turned to may lead or trail the heading
/// the robot senses, radians: beyond it the commanded heading is pulled along
/// ([`leash_rad`]). Without it a walker that could not yet turn at 1.2 rad/s
/// fell behind its commanded heading by up to pi and paid `heading` 3 x pi^2 = 30
/// a step, a hundred times standing's `alive`, so that falling at once paid best;
/// with it `heading` costs at most 3 x 0.5^2 = 0.75 a step, and `turn` pays the
/// turn's rate.
pub const HEADING_LEASH_RAD: f64 = 0.5;

/// `turned_rad` (the heading the commands have turned since the start) pulled to
/// within [`HEADING_LEASH_RAD`] of `sensed_rad` (the heading the robot senses
/// since the start); both unwrapped or not, the difference is wrapped.
///
/// ```
/// use gait_tasks::joint_walk::command::{HEADING_LEASH_RAD, leash_rad};
/// assert_eq!(leash_rad(0.3, 0.0), 0.3);
/// assert!((leash_rad(2.0, 0.0) - HEADING_LEASH_RAD).abs() < 1e-12);
/// assert!((leash_rad(-2.0, 0.1) - (0.1 - HEADING_LEASH_RAD)).abs() < 1e-12);
/// ```
pub fn leash_rad(turned_rad: f64, sensed_rad: f64) -> f64 {
    let lead = crate::wrap_rad(turned_rad - sensed_rad);
    turned_rad - lead + lead.clamp(-HEADING_LEASH_RAD, HEADING_LEASH_RAD)
}

/// The commands of one episode: the one in force, when the next is drawn, and
/// the heading the yaw-rate commands have turned so far.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CommandClock {
    seed: u64,
    drawn: u64,
    pub(crate) now: Command,
    next_s: f64,
    /// The heading the commands have turned since the episode began, radians.
    pub(crate) turned_rad: f64,
}

impl CommandClock {
    /// The commands of the episode seeded by `seed` that begins at world time
    /// `now_s`; `fixed` in place of drawn ones if given (a held command, as
    /// `eval --command` asks).
    pub(crate) fn new(
        sampling: &CommandSampling,
        fixed: Option<Command>,
        seed: u64,
        now_s: f64,
    ) -> Self {
        let seed = gait_env::derive_seed(seed, "commands");
        let (now, hold) = match fixed {
            Some(c) => (c, f64::INFINITY),
            None => sampling.draw(seed, 0),
        };
        CommandClock {
            seed,
            drawn: 1,
            now,
            next_s: now_s + hold,
            turned_rad: 0.0,
        }
    }

    /// The commanded heading turned on over a control step of `dt_s`.
    pub(crate) fn turn(&mut self, dt_s: f64) {
        self.turned_rad += self.now.yaw_rate_rad_s * dt_s;
    }

    /// The commanded heading kept on its leash of the heading sensed since the
    /// start ([`leash_rad`]).
    pub(crate) fn leash(&mut self, sensed_rad: f64) {
        self.turned_rad = leash_rad(self.turned_rad, sensed_rad);
    }

    /// The next command drawn if it is due by world time `now_s`.
    pub(crate) fn redraw_if_due(&mut self, sampling: &CommandSampling, now_s: f64) {
        if now_s + 1e-9 >= self.next_s {
            let (command, hold) = sampling.draw(self.seed, self.drawn);
            self.drawn += 1;
            self.now = command;
            self.next_s += hold;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_cover_standing_single_parts_and_mixes_within_their_ranges() {
        let s = CommandSampling::default();
        let (mut still, mut single, mut mixed) = (0, 0, 0);
        for k in 0..1000 {
            let (c, hold) = s.draw(7, k);
            assert!((4.0..=10.0).contains(&hold));
            assert!((-0.1..=0.25).contains(&c.vx_m_s), "{c:?}");
            assert!((-0.08..=0.08).contains(&c.vy_m_s), "{c:?}");
            assert!((-1.0..=1.0).contains(&c.yaw_rate_rad_s), "{c:?}");
            match c.parts().iter().filter(|p| **p != 0.0).count() {
                0 => still += 1,
                1 => single += 1,
                _ => mixed += 1,
            }
            assert_eq!(s.draw(7, k), (c, hold), "one stream a draw");
        }
        // About 10 %, 50 % and 40 %.
        assert!((60..=140).contains(&still), "{still}");
        assert!((440..=560).contains(&single), "{single}");
        assert!((340..=460).contains(&mixed), "{mixed}");
        assert!(Command::default().is_still());
    }

    #[test]
    fn bad_sampling_names_the_field() {
        let bad = CommandSampling {
            vx_range_m_s: [0.3, 0.1],
            ..CommandSampling::default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(
            e.contains("joint_walk.commands.vx_range_m_s") && e.contains("[0.3, 0.1]"),
            "{e}"
        );
        let shares = CommandSampling {
            still_share: 0.6,
            single_share: 0.6,
            ..CommandSampling::default()
        };
        assert!(
            shares
                .validate()
                .unwrap_err()
                .to_string()
                .contains("single_share")
        );
    }
}
