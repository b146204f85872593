//! Every robot of `robots/` from its files alone: it loads, stands 10 s in StandInit,
//! its force sensors carry m·g, its two feet's ZMPs mirror each other, its leg
//! servos answer a step, and its `[mirror]` is the mirror image of its physics. A
//! new robot's folder is picked up without editing this file.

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

/// A posture off StandInit on every joint with a motor, by up to 0.12 rad each way
/// (a fixed pattern, inside the ranges of both the joint and its mirror image); a
/// joint without a motor of its own is left as StandInit has it.
fn lopsided(robot: &RobotModel) -> gait_robot::Joints<f64> {
    let mirror = robot.mirror.as_ref().unwrap();
    let mut t = robot.stand_init;
    for (k, j) in robot.joints.ids().enumerate() {
        if robot.joints.is_normalised(j) || robot.joints.follows(j).is_some() {
            continue;
        }
        let (twin, sign) = mirror.image(j);
        let [lo, hi] = robot.joint_range[j];
        let [tlo, thi] = robot.joint_range[twin].map(|v| sign * v);
        let (lo, hi) = (lo.max(tlo.min(thi)), hi.min(tlo.max(thi)));
        let offset = 0.12 * [1.0, -0.6, 0.35, -1.0, 0.8][k % 5];
        t[j] = (t[j] + offset).clamp(lo + 1e-3, hi - 1e-3);
    }
    // A joint that follows another's motor keeps its StandInit value here: what the
    // servos hold, and what the mirror reads, is its leader's.
    t
}

#[test]
fn every_robots_mirror_image_is_the_physics_mirror() {
    each_robot(|robot, mut w| {
        // A robot without a `[mirror]` has nothing to check here.
        let Some(mirror) = robot.mirror.as_ref() else {
            return;
        };
        // On the stand, so that only the joints place the feet and hands.
        let mut hold = |targets: &gait_robot::Joints<f64>| {
            w.reset();
            w.set_on_stand(true).unwrap();
            w.set_targets_clamped(targets);
            w.run_for(1.5).unwrap();
            let truth = w.ground_truth();
            let rel = |p: [f64; 3]| [0, 1, 2].map(|k| p[k] - truth.torso_pos[k]);
            (w.sense().joints, truth.foot_pos.map(rel), w.hands_truth())
        };
        let posture = lopsided(robot);
        let (joints, feet, hands) = hold(&posture);
        let (m_joints, m_feet, m_hands) = hold(&mirror.apply(&posture));
        for j in robot.joints.ids() {
            let (twin, sign) = mirror.image(j);
            assert!(
                (m_joints[twin] - sign * joints[j]).abs() < 2e-3,
                "{}: {} read {:.4} rad, its mirror image {} {:.4}",
                robot.name,
                robot.joint_name(j),
                joints[j],
                robot.joint_name(twin),
                m_joints[twin]
            );
        }
        // Each foot (hand) stands where the other one's mirror image does: y flips.
        let flip = |p: [f64; 3]| [p[0], -p[1], p[2]];
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 2e-3);
        for k in 0..2 {
            assert!(
                close(m_feet[1 - k], flip(feet[k])),
                "{}: foot {k} at {:?}, the mirror's other foot at {:?}",
                robot.name,
                feet[k],
                m_feet[1 - k]
            );
            if let (Some(h), Some(m)) = (hands, m_hands) {
                assert!(
                    close(m[1 - k], flip(h[k])),
                    "{}: hand {k} at {:?}, the mirror's other hand at {:?}",
                    robot.name,
                    h[k],
                    m[1 - k]
                );
            }
        }
        // The posture is lopsided enough for the test to see a wrong sign.
        assert!((feet[0][1] + feet[1][1]).abs() > 5e-3, "{feet:?}");
    });
}
