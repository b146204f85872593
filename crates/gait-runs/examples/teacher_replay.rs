//! The teacher's cycle replayed open loop through the joint walk's actions: how far
//! the robot goes in 20 s, and whether it falls (a measure, not a test).
//!
//! `cargo run --release -p gait-runs --example teacher_replay -- [MODE] [STEP_M] [PERIOD_S] [SCALE]`
use std::path::Path;

use gait_env::Env;
use gait_robot::RobotModel;
use gait_runs::teacher::{TeacherSettings, fit_posture, teacher_cycle};
use gait_sim::SimConfig;
use gait_tasks::{JointWalkConfig, JointWalkEnv};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let robot =
        RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
            .unwrap();
    let teacher = TeacherSettings {
        mode: args.first().cloned().unwrap_or("fast".into()),
        step_length_m: args.get(1).map(|s| s.parse().unwrap()),
        step_period_s: args.get(2).map(|s| s.parse().unwrap()),
        step_height_m: None,
        command_grid: None,
    };
    let mut task = JointWalkConfig {
        action_scale_rad: args.get(3).map_or(0.4, |s| s.parse().unwrap()),
        ..JointWalkConfig::default()
    };
    let cycle = teacher_cycle(&robot, &teacher, task.control_dt_s).unwrap();
    fit_posture(&mut task, &cycle, &robot).unwrap();
    task.reference = Some(cycle.clone());
    let ids = cycle.resolve(&robot).unwrap();
    let mut env = JointWalkEnv::new(&robot, SimConfig::default(), task.clone()).unwrap();
    let legs = env.legs().clone();
    env.reset(Some(1)).unwrap();
    let (mut ret, mut imitation) = (0.0, 0.0);
    for k in 0..1000u32 {
        let phase = (f64::from(k + 1) * task.control_dt_s * task.clock_hz()).fract();
        let reference = cycle.at(phase);
        let action: Vec<f32> = legs
            .actuated()
            .iter()
            .map(|&j| {
                let r = ids
                    .iter()
                    .position(|&i| i == j)
                    .map_or(legs.default_posture()[j], |p| reference[p]);
                (((r - legs.default_posture()[j]) / task.action_scale_rad) as f32).clamp(-1.0, 1.0)
            })
            .collect();
        let s = env.step(action).unwrap();
        ret += s.reward.total();
        imitation += s.reward.term("imitation").unwrap_or(0.0);
        if s.done() || k % 250 == 249 {
            println!(
                "{:.2} s: forward {:.3} m, height {:.3} m, fell {}, return {ret:.1}, imitation {:.2} a step",
                f64::from(k + 1) * 0.02,
                s.info.forward_m,
                s.info.torso_height_m,
                s.terminated,
                imitation / f64::from(k + 1) as f32
            );
        }
        if s.done() {
            break;
        }
    }
}
