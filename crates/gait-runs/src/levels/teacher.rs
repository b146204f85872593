//! The ZMP walking engine as the continuous walk's teacher: one steady gait
//! cycle of its joint targets, from the left foot's lift-off, sampled at the
//! walk's control rate, for the `imitation` term
//! ([`gait_tasks::joint_walk::ReferenceCycle`]). The engine runs kinematically
//! (no physics): the cycle is what it commands, not what a robot did.

use gait_robot::RobotModel;
use gait_tasks::joint_walk::{ReferenceCycle, ReferenceGrid};
use gait_walk::path::Velocity;
use gait_walk::{Phase, WalkCommand, WalkEngine, WalkSettings};
use serde::{Deserialize, Serialize};

use crate::eval::baseline::walk_body;
use crate::runner::error::{Result, RunError};

/// The preset's `[joint_walk.teacher]`: which engine walk teaches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeacherSettings {
    /// The engine's mode (`normal`, `fast`), on the robot's walking body.
    pub mode: String,
    /// Its step length instead of the mode's, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_length_m: Option<f64>,
    /// Its step period instead of the mode's, seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_period_s: Option<f64>,
    /// Its swing foot's height instead of the mode's, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_height_m: Option<f64>,
    /// The command walker's teacher: the engine walks by velocity at each point
    /// of this grid and each cycle teaches the commands around it
    /// ([`ReferenceGrid`]). Default none: one cycle straight ahead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command_grid: Option<CommandGrid>,
}

/// The `[joint_walk.teacher.command_grid]` table: the commands the engine walks
/// for the command walker's teacher, each axis ascending.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandGrid {
    /// Forward speeds, m/s.
    pub forward_m_s: Vec<f64>,
    /// Leftward speeds, m/s.
    pub left_m_s: Vec<f64>,
    /// Yaw rates (left +), rad/s.
    pub turn_rad_s: Vec<f64>,
}

/// Steps the engine walks before the cycle is taken (the start-up is not steady).
const SETTLE_STEPS: f64 = 4.0;

/// One steady cycle of the teacher's leg targets at `control_dt_s`, walking
/// straight ahead.
pub fn teacher_cycle(
    robot: &RobotModel,
    teacher: &TeacherSettings,
    control_dt_s: f64,
) -> Result<ReferenceCycle> {
    walk_cycle(robot, teacher, control_dt_s, None)
}

/// The command walker's teacher: one steady cycle at each point of the
/// teacher's `command_grid`, the engine walking by velocity.
pub fn teacher_grid(
    robot: &RobotModel,
    teacher: &TeacherSettings,
    control_dt_s: f64,
) -> Result<Option<ReferenceGrid>> {
    let Some(grid) = &teacher.command_grid else {
        return Ok(None);
    };
    for (name, axis) in [
        ("forward_m_s", &grid.forward_m_s),
        ("left_m_s", &grid.left_m_s),
        ("turn_rad_s", &grid.turn_rad_s),
    ] {
        let ascending = axis.windows(2).all(|w| w[0] < w[1]);
        if axis.is_empty() || axis.len() > 9 || !ascending || axis.iter().any(|v| !v.is_finite()) {
            return Err(RunError::invalid(
                format!("joint_walk.teacher.command_grid.{name}"),
                format!("{axis:?}"),
                "must be 1-9 finite values in ascending order".to_owned(),
            ));
        }
    }
    let mut cycles = Vec::new();
    for &forward_m_s in &grid.forward_m_s {
        for &left_m_s in &grid.left_m_s {
            for &turn_rad_s in &grid.turn_rad_s {
                let v = Velocity {
                    forward_m_s,
                    left_m_s,
                    turn_rad_s,
                };
                cycles.push(walk_cycle(robot, teacher, control_dt_s, Some(v))?);
            }
        }
    }
    Ok(Some(ReferenceGrid {
        forward_m_s: grid.forward_m_s.clone(),
        left_m_s: grid.left_m_s.clone(),
        turn_rad_s: grid.turn_rad_s.clone(),
        cycles,
    }))
}

/// One steady cycle of the teacher's leg targets at `control_dt_s`, straight
/// ahead or (with `velocity`) walking by velocity.
fn walk_cycle(
    robot: &RobotModel,
    teacher: &TeacherSettings,
    control_dt_s: f64,
    velocity: Option<Velocity>,
) -> Result<ReferenceCycle> {
    let bad = |field: &str, value: String, rule: &str| {
        RunError::invalid(
            format!("joint_walk.teacher.{field}"),
            value,
            rule.to_owned(),
        )
    };
    let mut settings = WalkSettings::preset(&teacher.mode)
        .ok_or_else(|| bad("mode", teacher.mode.clone(), "is normal or fast"))?
        .with_body(walk_body(robot)?);
    settings.step_length_m = teacher.step_length_m.unwrap_or(settings.step_length_m);
    settings.step_period_s = teacher.step_period_s.unwrap_or(settings.step_period_s);
    settings.step_height_m = teacher.step_height_m.unwrap_or(settings.step_height_m);
    let ticks_per_control = (control_dt_s / settings.dt_s).round();
    if (ticks_per_control * settings.dt_s - control_dt_s).abs() > 1e-9 || ticks_per_control < 1.0 {
        return Err(bad(
            "mode",
            teacher.mode.clone(),
            "ticks at a period that does not divide the walk's control_dt_s",
        ));
    }
    let period_s = 2.0 * settings.step_period_s;
    let frames = (period_s / control_dt_s).round() as usize;
    if (frames as f64 * control_dt_s - period_s).abs() > 1e-9 {
        return Err(bad(
            "step_period_s",
            settings.step_period_s.to_string(),
            "twice it must be a whole number of the walk's control steps",
        ));
    }
    let mut engine = WalkEngine::new(settings.clone(), robot)
        .map_err(|e| RunError::invalid("joint_walk.teacher", &teacher.mode, e.to_string()))?;
    let command = match velocity {
        Some(v) => WalkCommand::Velocity(v, 60.0),
        None => WalkCommand::Duration(60.0),
    };
    engine
        .command(command)
        .map_err(|e| RunError::invalid("joint_walk.teacher", &teacher.mode, e.to_string()))?;
    // Walk on past the start-up, then to the left foot's next lift-off.
    let settle_ticks = (SETTLE_STEPS * settings.step_period_s / settings.dt_s) as usize;
    let mut walking = 0;
    let mut was_swinging = true;
    let mut tick = engine.tick(None);
    for _ in 0..1_000_000 {
        if tick.phase == Phase::Walking {
            walking += 1;
        }
        let lifts_off = tick.feet[0].swinging && !was_swinging;
        if walking > settle_ticks && lifts_off {
            break;
        }
        was_swinging = tick.feet[0].swinging;
        tick = engine.tick(None);
    }
    let legs = [robot.legs[0], robot.legs[1]];
    let ids: Vec<_> = legs
        .iter()
        .flat_map(|l| {
            [
                l.hip_yaw,
                l.hip_roll,
                l.hip_pitch,
                l.knee_pitch,
                l.ankle_pitch,
                l.ankle_roll,
            ]
        })
        .collect();
    let mut cycle = Vec::with_capacity(frames);
    let mut out_of_reach = false;
    for _ in 0..frames {
        cycle.push(ids.iter().map(|&j| tick.joints[j]).collect());
        for _ in 0..ticks_per_control as usize {
            out_of_reach |= !tick.reachable;
            tick = engine.tick(None);
        }
    }
    let source = match velocity {
        Some(v) => format!(
            "baseline:{} by velocity ({} m/s forward, {} m/s left, {} rad/s; every {} s, lift {} m)",
            teacher.mode,
            v.forward_m_s,
            v.left_m_s,
            v.turn_rad_s,
            settings.step_period_s,
            settings.step_height_m
        ),
        None => format!(
            "baseline:{} (step {} m every {} s, lift {} m)",
            teacher.mode, settings.step_length_m, settings.step_period_s, settings.step_height_m
        ),
    };
    // A command whose steps the legs do not reach (a grid's corner that combines
    // the largest speeds and turn) still teaches: its targets clamped, and said.
    let source = if out_of_reach {
        format!("{source}, out of the legs' reach: clamped")
    } else {
        source
    };
    Ok(ReferenceCycle {
        source,
        period_s,
        joints: ids
            .iter()
            .map(|&j| robot.joint_name(j).to_owned())
            .collect(),
        frames: cycle,
    })
}

/// Sets `task`'s default posture to the cycle's mean hip, knee and ankle pitch
/// (both legs alike, as offsets from StandInit), so that the actions swing about
/// the posture the teacher walks in; refused when the cycle swings further from
/// it than the actions reach (`action_scale_rad`), unless the actions are added to
/// the cycle (`feedforward`).
pub fn fit_posture(
    task: &mut gait_tasks::JointWalkConfig,
    cycle: &ReferenceCycle,
    robot: &RobotModel,
) -> Result<()> {
    let ids = cycle.resolve(robot)?;
    let mean =
        |k: usize| cycle.frames.iter().map(|f| f[k]).sum::<f64>() / cycle.frames.len() as f64;
    let offset = |role: fn(&gait_robot::LegJoints) -> gait_robot::JointId| {
        let offsets: Vec<f64> = (robot.legs.iter().map(role))
            .filter_map(|j| {
                ids.iter()
                    .position(|&i| i == j)
                    .map(|k| mean(k) - robot.stand_init[j])
            })
            .collect();
        offsets.iter().sum::<f64>() / offsets.len().max(1) as f64
    };
    task.hip_pitch_offset_rad = offset(|l| l.hip_pitch);
    task.knee_offset_rad = offset(|l| l.knee_pitch);
    task.ankle_pitch_offset_rad = offset(|l| l.ankle_pitch);
    let legs = gait_tasks::joint_walk::LegLayout::new(robot, task);
    let default = legs.default_posture();
    let (k, swing) = (0..ids.len())
        .map(|k| {
            let j = ids[k];
            (
                k,
                cycle
                    .frames
                    .iter()
                    .map(|f| (f[k] - default[j]).abs())
                    .fold(0.0, f64::max),
            )
        })
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    // With the feed-forward the actions are a residual on the cycle, which need
    // not reach it.
    if !task.feedforward && swing > task.action_scale_rad + 1e-9 {
        return Err(RunError::invalid(
            "joint_walk.task.action_scale_rad",
            task.action_scale_rad,
            format!(
                "the teacher's {} swings {swing:.3} rad about its mean posture: give an action scale that reaches it",
                cycle.joints[k]
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nao() -> RobotModel {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml");
        RobotModel::load(path).unwrap()
    }

    /// The fast walk's cycle: 0.8 s of 40 frames at 50 Hz, leg joints only, each
    /// within the reach of the walk's actions around StandInit.
    #[test]
    fn the_fast_walks_cycle_is_sampled_at_the_control_rate_within_reach() {
        let robot = nao();
        let teacher = TeacherSettings {
            mode: "fast".into(),
            step_length_m: None,
            step_period_s: None,
            step_height_m: None,
            command_grid: None,
        };
        let cycle = teacher_cycle(&robot, &teacher, 0.02).unwrap();
        assert_eq!(
            (cycle.period_s, cycle.frames.len(), cycle.joints.len()),
            (0.8, 40, 12)
        );
        let ids = cycle.resolve(&robot).unwrap();
        let reach: f64 = ids
            .iter()
            .enumerate()
            .map(|(k, &j)| {
                cycle
                    .frames
                    .iter()
                    .map(|f| (f[k] - robot.stand_init[j]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        // Measured: 0.573 rad (the knee, the engine walking 0.30 m high); about
        // its mean posture the cycle swings at most 0.343 rad (the hip pitch).
        assert!(reach < 0.6, "{reach}");
        let mut task = gait_tasks::JointWalkConfig::default();
        fit_posture(&mut task, &cycle, &robot).unwrap_err();
        task.action_scale_rad = 0.4;
        fit_posture(&mut task, &cycle, &robot).unwrap();
        assert!(
            (task.knee_offset_rad - 0.270).abs() < 0.01,
            "{}",
            task.knee_offset_rad
        );
        assert!((task.hip_pitch_offset_rad + 0.159).abs() < 0.01);
        // A steady cycle: the knee bends and straightens again within it.
        let knee = cycle.joints.iter().position(|n| n == "LKneePitch").unwrap();
        let (lo, hi) = cycle
            .frames
            .iter()
            .map(|f| f[knee])
            .fold((9.0f64, -9.0f64), |(a, b), v| (a.min(v), b.max(v)));
        assert!(hi - lo > 0.05, "the swing knee moves: {lo}..{hi}");
        let bad = TeacherSettings {
            mode: "sprint".into(),
            ..teacher
        };
        let err = teacher_cycle(&robot, &bad, 0.02).unwrap_err();
        assert!(err.to_string().contains("joint_walk.teacher.mode"), "{err}");
    }

    /// The command walker's teacher: a cycle per command of the grid, each
    /// walking as commanded (the leg that leads a side step abducts, a turn yaws
    /// the hips, a walk back swings the hips the other way), and a grid of
    /// the wrong shape refused naming the field.
    #[test]
    fn the_command_grid_has_a_cycle_per_command_that_walks_it() {
        let robot = nao();
        let teacher = TeacherSettings {
            mode: "fast".into(),
            step_length_m: None,
            step_period_s: None,
            step_height_m: None,
            command_grid: Some(CommandGrid {
                forward_m_s: vec![-0.1, 0.0, 0.15],
                left_m_s: vec![-0.08, 0.0, 0.08],
                turn_rad_s: vec![-0.8, 0.0, 0.8],
            }),
        };
        let grid = teacher_grid(&robot, &teacher, 0.02).unwrap().unwrap();
        assert_eq!(grid.cycles.len(), 27);
        grid.resolve(&robot).unwrap();
        let joint = |name: &str| {
            grid.cycles[0]
                .joints
                .iter()
                .position(|n| n == name)
                .unwrap()
        };
        // Mid-way through the left foot's swing.
        let mid = |c: [f64; 3], name: &str| grid.at(c, 0.25)[joint(name)];
        let lead = |c: [f64; 3]| mid(c, "LHipPitch") - mid(c, "RHipPitch");
        // Measured: the lead of the left hip over the right -0.057 rad in place,
        // -0.351 forward, 0.185 back; the left hip's roll 0.125 in place, 0.381
        // stepping left; the hips' yaw 0 in place, -0.191 turning left, 0.194 right.
        let still = [0.0; 3];
        assert!(lead([0.15, 0.0, 0.0]) < lead(still) - 0.2);
        assert!(lead([-0.1, 0.0, 0.0]) > lead(still) + 0.1);
        let halfway = lead([0.075, 0.0, 0.0]);
        assert!((halfway - 0.5 * (lead(still) + lead([0.15, 0.0, 0.0]))).abs() < 1e-9);
        assert!(mid([0.0, 0.08, 0.0], "LHipRoll") > mid(still, "LHipRoll") + 0.2);
        assert_eq!(mid(still, "LHipYawPitch"), 0.0);
        assert!(mid([0.0, 0.0, 0.8], "LHipYawPitch") < -0.15);
        assert!(mid([0.0, 0.0, -0.8], "LHipYawPitch") > 0.15);
        let bad = TeacherSettings {
            command_grid: Some(CommandGrid {
                forward_m_s: vec![0.1, 0.0],
                left_m_s: vec![0.0],
                turn_rad_s: vec![0.0],
            }),
            ..teacher
        };
        let err = teacher_grid(&robot, &bad, 0.02).unwrap_err();
        assert!(
            err.to_string().contains("command_grid.forward_m_s"),
            "{err}"
        );
    }
}
