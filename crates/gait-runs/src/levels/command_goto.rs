//! Level 3 over the command walker: the `goto` task's markers reached by one
//! learned walker that follows velocity commands, the commands chosen by a plain
//! geometric controller from the robot's own estimate of where the marker is
//! (`eval task:goto-geometric:DIR`). The same markers, trials, reach, tolerance,
//! odometry and time limit as the DQN `goto` ([`crate::levels::goto`]), so that the two
//! compare row for row.
//!
//! The controller, every [`COMMAND_EVERY_S`]: far from the marker it turns towards
//! it (in place when it is more than [`TURN_FIRST_DEG`] off the bow) and walks
//! there, faster the farther; near it (within [`NEAR_M`]) it steps onto it
//! sideways and backwards as needed while it turns to the heading to face; once
//! its estimate is within the reach and the tolerance (less the stop margins), it
//! stops and the trial ends.

use gait_robot::RobotModel;
use gait_sim::{Odometry, SimConfig, World};
use gait_tasks::wrap_rad;
use serde::{Deserialize, Serialize};

use crate::eval::trials::Gait;
use crate::levels::goto::{GotoConfig, Marker, TaskReport, TaskSummary, TaskTrial};
use crate::levels::joint_walker::JointWalkerGait;
use crate::runner::error::{Result, ResultExt, RunError};

/// How often the controller chooses a command, seconds.
pub const COMMAND_EVERY_S: f64 = 0.2;
/// Beyond this bearing the robot turns in place before it walks, degrees.
pub const TURN_FIRST_DEG: f64 = 35.0;
/// Within this distance of the marker the robot steps onto it and turns to face,
/// metres.
pub const NEAR_M: f64 = 0.25;

/// The geometric controller's limits and gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GeometricGoto {
    /// The fastest forward command, m/s.
    pub max_vx_m_s: f64,
    /// The fastest sideways (and backward) command near the marker, m/s.
    pub max_vy_m_s: f64,
    /// The fastest turn command, rad/s.
    pub max_yaw_rate_rad_s: f64,
    /// The least speed a command asks while the marker is out of reach, m/s: a
    /// smaller one is a standing command to the walker.
    pub min_speed_m_s: f64,
    /// Forward speed per metre of distance, 1/s.
    pub distance_gain: f64,
    /// Yaw rate per radian of bearing or heading error, 1/s.
    pub yaw_gain: f64,
}

impl Default for GeometricGoto {
    fn default() -> Self {
        GeometricGoto {
            max_vx_m_s: 0.2,
            max_vy_m_s: 0.08,
            max_yaw_rate_rad_s: 0.6,
            min_speed_m_s: 0.04,
            distance_gain: 0.6,
            yaw_gain: 1.5,
        }
    }
}

impl GeometricGoto {
    /// The command (forward m/s, leftward m/s, turning left rad/s) for a marker
    /// `rel` ahead and to the left (metres, the robot's frame) with the heading to
    /// face `heading_error_rad` to the left; zero once `arrived`.
    pub fn command(&self, rel: [f64; 2], heading_error_rad: f64, arrived: bool) -> [f64; 3] {
        if arrived {
            return [0.0; 3];
        }
        let d = rel[0].hypot(rel[1]);
        let turn = |angle: f64| {
            (self.yaw_gain * angle).clamp(-self.max_yaw_rate_rad_s, self.max_yaw_rate_rad_s)
        };
        if d > NEAR_M {
            let bearing = rel[1].atan2(rel[0]);
            if bearing.abs() > TURN_FIRST_DEG.to_radians() {
                return [0.0, 0.0, turn(bearing)];
            }
            let vx = (self.distance_gain * d).clamp(self.min_speed_m_s, self.max_vx_m_s);
            return [vx * bearing.cos(), 0.0, turn(bearing)];
        }
        // Near: step onto the marker in the robot's frame, turning to face.
        let gain = self.distance_gain * 2.0;
        let mut v = [
            (gain * rel[0]).clamp(-self.max_vy_m_s, self.max_vx_m_s),
            (gain * rel[1]).clamp(-self.max_vy_m_s, self.max_vy_m_s),
        ];
        let speed = v[0].hypot(v[1]);
        if speed > 0.0 && speed < self.min_speed_m_s && d > 0.02 {
            v = v.map(|x| x * self.min_speed_m_s / speed);
        }
        [v[0], v[1], turn(heading_error_rad)]
    }
}

/// Runs `trials` trials of the `goto` task (`config`'s markers, reach, tolerance,
/// odometry, stop margins and time limit) with the command walker in `walker`
/// under `controller`, trial k seeded as the DQN task's (`derive_seed_indexed(seed,
/// "task-trial", k)`: the same markers), each from the walker's start posture
/// perturbed by up to `perturb_deg` a joint, on `sim`, falls by ground truth.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_command_goto(
    walker: &std::path::Path,
    robot: &RobotModel,
    sim: &SimConfig,
    config: &GotoConfig,
    controller: &GeometricGoto,
    trials: usize,
    seed: u64,
    perturb_deg: f64,
    progress: &mut dyn FnMut(&TaskTrial),
) -> Result<TaskReport> {
    if trials == 0 || trials > 10_000 {
        return Err(RunError::invalid(
            "trials",
            trials,
            "give 1 to 10000 trials",
        ));
    }
    config.validate()?;
    let mut gait = JointWalkerGait::load(walker, robot)?
        .command_walker("`eval goto:DIR`")?
        .with_command([0.0; 3])?;
    let mut world = World::new(robot, sim.clone()).context("building the simulated world")?;
    let steps = (world.config()).steps_per(gait.control_dt_s(), "the walker's control step")?;
    let mut start = gait_tasks::StartCache::default();
    let mut rows = Vec::with_capacity(trials);
    for k in 0..trials {
        let trial_seed = gait_learn::derive_seed_indexed(seed, "task-trial", k as u64);
        let row = run_trial(
            &mut gait,
            &mut world,
            &mut start,
            steps,
            config,
            controller,
            k,
            trial_seed,
            perturb_deg,
        )
        .with_context(|| format!("goto trial {k} of walker {}", walker.display()))?;
        progress(&row);
        rows.push(row);
    }
    Ok(TaskReport {
        task: format!("goto-geometric:{}", walker.display()),
        perturb_deg,
        seed,
        summary: TaskSummary::of(&rows),
        rows,
    })
}

#[allow(clippy::too_many_arguments)]
fn run_trial(
    gait: &mut JointWalkerGait,
    world: &mut World,
    start: &mut gait_tasks::StartCache,
    steps: usize,
    config: &GotoConfig,
    controller: &GeometricGoto,
    trial: usize,
    seed: u64,
    perturb_deg: f64,
) -> Result<TaskTrial> {
    world.reset_with_seed(seed);
    let stream = gait_env::derive_seed(seed, "start perturbation");
    let posture = gait.start_posture();
    start.start(world, posture.as_ref(), perturb_deg, stream, seed)?;
    let marker = Marker::draw(config, seed);
    let t0 = world.ground_truth();
    let mid = t0.feet_midpoint();
    let marker_world = [mid[0] + marker.xy_m[0], mid[1] + marker.xy_m[1]];
    let heading_world = t0.yaw + marker.heading_rad;
    let mut odometry = Odometry::about(config.odometry);
    let first = world.sense();
    odometry.update(world, &first);
    let yaw0 = first.imu.yaw;
    gait.start(world)?;
    let dt = gait.control_dt_s();
    let every = ((COMMAND_EVERY_S / dt).round() as usize).max(1);
    let ticks = (config.max_episode_s / dt).round() as usize;
    let (reach, tolerance) = (
        config.reach_m - config.stop_margin_m,
        (config.heading_tolerance_deg - config.stop_margin_deg).to_radians(),
    );
    let (mut fell, mut arrived, mut done) = (false, false, 0);
    for k in 0..ticks {
        let sensors = world.sense();
        odometry.update(world, &sensors);
        if k % every == 0 {
            // The marker by the robot's own account: odometry's feet midpoint and
            // the inertial unit's heading since the start.
            let yaw = sensors.imu.yaw - yaw0;
            let p = odometry.feet_moved_m();
            let d = [marker.xy_m[0] - p[0], marker.xy_m[1] - p[1]];
            let (s, c) = yaw.sin_cos();
            let rel = [c * d[0] + s * d[1], -s * d[0] + c * d[1]];
            let error = wrap_rad(marker.heading_rad - yaw);
            arrived = rel[0].hypot(rel[1]) <= reach && error.abs() <= tolerance;
            if arrived {
                break;
            }
            gait.set_command(controller.command(rel, error, false))?;
        }
        gait.tick(world, &sensors)?;
        world.step_n(steps)?;
        done = k + 1;
        if world.ground_truth().fell {
            fell = true;
            break;
        }
    }
    let t = world.ground_truth();
    let at = t.feet_midpoint();
    let distance = (marker_world[0] - at[0]).hypot(marker_world[1] - at[1]);
    let heading_error = wrap_rad(heading_world - t.yaw);
    Ok(TaskTrial {
        trial,
        seed,
        marker_m: marker.xy_m,
        goal_heading_deg: marker.heading_rad.to_degrees(),
        success: !fell
            && distance <= config.reach_m
            && heading_error.abs().to_degrees() <= config.heading_tolerance_deg,
        reached_by_estimate: arrived,
        fell,
        time_s: done as f64 * dt,
        final_distance_m: distance,
        final_heading_error_deg: heading_error.to_degrees(),
        activities: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_controller_turns_first_walks_on_then_steps_on_and_faces() {
        let g = GeometricGoto::default();
        // Behind: turn in place towards it, its way.
        let [vx, vy, wz] = g.command([-1.0, 0.1], 0.0, false);
        assert_eq!((vx, vy), (0.0, 0.0));
        assert!(wz > 0.0 && wz <= g.max_yaw_rate_rad_s);
        assert!(g.command([-1.0, -0.1], 0.0, false)[2] < 0.0);
        // Ahead and far: walk at the fastest, steering.
        let [vx, vy, wz] = g.command([1.5, 0.2], 0.0, false);
        assert!((vx - g.max_vx_m_s * (0.2f64).atan2(1.5).cos()).abs() < 1e-9);
        assert!(vy == 0.0 && wz > 0.0);
        // Near, to the left and facing wrong: step left, turn to face.
        let [vx, vy, wz] = g.command([0.0, 0.1], -0.5, false);
        assert!(vx.abs() < 1e-9 && vy > 0.0 && wz < 0.0);
        // Near but a little ahead: not a standing command.
        let [vx, vy, _] = g.command([0.03, 0.0], 0.0, false);
        assert!(vx.hypot(vy) >= g.min_speed_m_s - 1e-12, "{vx}");
        assert_eq!(g.command([0.5, 0.5], 1.0, true), [0.0; 3]);
    }
}
