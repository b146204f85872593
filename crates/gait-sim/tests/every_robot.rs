//! Every robot of `robots/` from its files alone: it loads, stands 10 s in StandInit,
//! its force sensors carry m·g, its two feet's ZMPs mirror each other, and its leg
//! servos answer a step. A new robot's folder is picked up without editing this file.

use std::path::{Path, PathBuf};

use gait_robot::RobotModel;
use gait_sim::{SimConfig, World};

/// Every `robots/NAME/NAME.toml` of the project.
fn robot_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|dir| dir.is_dir())
        .map(|dir| {
            let name = dir.file_name().unwrap().to_string_lossy().into_owned();
            dir.join(format!("{name}.toml"))
        })
        .collect();
    files.sort();
    assert!(files.len() >= 2, "robots/ holds {files:?}");
    files
}

fn each_robot(check: impl Fn(&RobotModel, World)) {
    for file in robot_files() {
        let robot = RobotModel::load(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let world = World::new(&robot, SimConfig::default())
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        check(&robot, world);
    }
}

#[test]
fn every_robot_stands_ten_seconds_upright() {
    each_robot(|robot, mut w| {
        let start = w.ground_truth();
        let mut max_tilt: f64 = 0.0;
        for _ in 0..100 {
            w.run_for(0.1).unwrap();
            let t = w.ground_truth();
            assert!(!t.fell, "{}: fell at {:.2} s", robot.name, w.time());
            max_tilt = max_tilt.max(t.tilt);
        }
        let end = w.ground_truth();
        assert!(
            max_tilt < 5f64.to_radians(),
            "{}: tilt {:.2} deg",
            robot.name,
            max_tilt.to_degrees()
        );
        // Stands still: the torso neither sinks nor slides.
        let moved = (0..3)
            .map(|k| (end.torso_pos[k] - start.torso_pos[k]).abs())
            .fold(0.0, f64::max);
        assert!(moved < 0.005, "{}: torso moved {moved:.4} m", robot.name);
    });
}

#[test]
fn every_robots_force_sensors_carry_its_weight_and_mirror() {
    each_robot(|robot, mut w| {
        w.run_for(2.0).unwrap();
        let s = w.sense();
        let weight = w.robot_weight_n();
        assert!(
            (s.fsr_total() - weight).abs() < 0.02 * weight,
            "{}: FSR sum {:.2} N, m g {:.2} N",
            robot.name,
            s.fsr_total(),
            weight
        );
        // Both feet carry about half, and their ZMPs mirror: x (across) flips, y
        // (along) stays.
        let [l, r] = [0, 1].map(|k| s.fsr[k].total());
        assert!(
            (l - r).abs() < 0.05 * weight,
            "{}: {l:.2} N / {r:.2} N",
            robot.name
        );
        let [zl, zr] = [s.zmp[0].unwrap(), s.zmp[1].unwrap()];
        assert!(
            (zl[0] + zr[0]).abs() < 1e-3 && (zl[1] - zr[1]).abs() < 1e-3,
            "{}: ZMP left {zl:?} m, right {zr:?} m",
            robot.name
        );
    });
}

#[test]
fn every_robots_leg_servos_answer_a_step() {
    each_robot(|robot, mut w| {
        for leg in &robot.legs {
            for joint in leg.chain() {
                if robot.joints.follows(joint).is_some() {
                    continue; // moved by its leader's motor
                }
                w.reset();
                w.set_on_stand(true).unwrap();
                w.run_for(1.0).unwrap();
                // 3 degrees towards the middle of the joint's range.
                let [lo, hi] = robot.joint_range[joint];
                let now = w.targets()[joint];
                let step = 3f64.to_radians() * if now < 0.5 * (lo + hi) { 1.0 } else { -1.0 };
                let q0 = w.sense().joints[joint];
                w.set_target(joint, now + step).unwrap();
                let (mut t63, mut peak) = (None, 0.0f64);
                for k in 1..=500 {
                    w.step().unwrap();
                    let moved = (w.sense().joints[joint] - q0) / step;
                    peak = peak.max(moved);
                    if t63.is_none() && moved >= 0.63 {
                        t63 = Some(k as f64 * w.config().timestep_s);
                    }
                }
                let name = robot.joint_name(joint);
                let t63 =
                    t63.unwrap_or_else(|| panic!("{}: {name} never reached 63 %", robot.name));
                let end = (w.sense().joints[joint] - q0) / step;
                assert!(
                    (0.01..=0.2).contains(&t63),
                    "{}: {name} reached 63 % after {t63:.3} s",
                    robot.name
                );
                assert!(
                    peak < 1.6 && (0.8..=1.1).contains(&end),
                    "{}: {name} peaked at {peak:.2} and ended at {end:.2} of its step",
                    robot.name
                );
            }
        }
    });
}
