//! Sonars, falls, determinism, snapshots, servo response and bad settings.

use crate::common;

use common::{joint, nao, ramp_to, stand_with, world};
use gait_sim::{SensorNoise, SimConfig, SimError, World};

#[test]
fn sonar_reads_a_wall_at_half_a_metre() {
    let mut w = world();
    // Place the wall so that its face is 0.50 m ahead of the sonar transducers.
    let sonar_x = 0.0537 + w.ground_truth().torso_pos[0];
    w.place_wall(sonar_x + 0.50);
    w.run_for(0.01).unwrap();
    let s = w.sense();
    for (k, d) in s.sonar.iter().enumerate() {
        assert!((d - 0.50).abs() <= 0.01, "sonar {k} reads {d} m");
    }
    // Out of range (farther than 0.80 m) reads the documented no-echo value.
    w.place_wall(2.0);
    w.run_for(0.01).unwrap();
    let no_echo = w.robot().sonar.no_echo_m;
    assert_eq!(w.sense().sonar, [no_echo, no_echo]);
    // Closer than the minimum range reads the minimum range.
    w.place_wall(sonar_x + 0.1);
    w.run_for(0.01).unwrap();
    let min = w.robot().sonar.min_range_m;
    assert_eq!(w.sense().sonar, [min, min]);
}

#[test]
fn a_strong_push_ends_in_a_fall_the_ground_truth_reports() {
    let mut w = world();
    w.run_for(0.5).unwrap();
    assert!(!w.ground_truth().fell);
    w.push_torso([40.0, 0.0, 0.0]);
    w.run_for(0.3).unwrap();
    w.push_torso([0.0, 0.0, 0.0]);
    w.run_for(2.5).unwrap();
    let t = w.ground_truth();
    assert!(
        t.fell,
        "torso at {:?}, tilt {:.1} deg",
        t.torso_pos,
        t.tilt.to_degrees()
    );
    // Forward push, forward fall.
    assert!(t.torso_pos[0] > 0.1);
}

#[test]
fn a_small_push_does_not_topple_it() {
    let mut w = world();
    w.run_for(0.5).unwrap();
    w.push_torso([3.0, 0.0, 0.0]);
    w.run_for(0.1).unwrap();
    w.push_torso([0.0, 0.0, 0.0]);
    w.run_for(2.0).unwrap();
    assert!(!w.ground_truth().fell);
}

/// A fixed command sequence; returns every sensor value as bits.
fn trace(w: &mut World) -> Vec<u64> {
    let mut out = Vec::new();
    for k in 0..20 {
        let d = if k % 2 == 0 { -3.0 } else { 2.0 };
        let goal = stand_with(w, &[(joint("LAnklePitch"), d), (joint("RKneePitch"), d)]);
        w.set_targets_clamped(&goal);
        w.run_for(0.05).unwrap();
        let s = w.sense();
        out.extend(s.joints.as_slice().iter().map(|v| v.to_bits()));
        out.extend(s.fsr.iter().flat_map(|f| f.0).map(f64::to_bits));
        out.extend(s.sonar.iter().map(|v| v.to_bits()));
        out.extend([s.imu.angle_x, s.imu.angle_y, s.imu.yaw].map(f64::to_bits));
    }
    out
}

#[test]
fn readings_aside_leave_the_worlds_noise_stream_alone() {
    use rand::SeedableRng;
    let config = SimConfig {
        noise: SensorNoise {
            joint_rad: 0.002,
            fsr_n: 0.2,
            imu_angle_rad: 0.003,
            sonar_m: 0.005,
        },
        seed: 3,
        ..SimConfig::default()
    };
    let robot = nao();
    let (mut a, mut b) = (
        World::new(&robot, config.clone()).unwrap(),
        World::new(&robot, config).unwrap(),
    );
    let mut aside = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let first = a.sense();
    assert_eq!(first, b.sense());
    // Readings with a stream of their own between the world's readings: noisy, and the
    // world's next reading is the one it gives without them.
    let (x, y) = (a.sense_aside(&mut aside), a.sense_aside(&mut aside));
    assert_ne!(x, y, "the aside stream draws noise too");
    assert_ne!(x, first);
    assert_eq!(a.sense(), b.sense());
}

#[test]
fn same_seed_same_commands_bit_identical_traces() {
    let noise = SensorNoise {
        joint_rad: 0.002,
        fsr_n: 0.2,
        imu_angle_rad: 0.003,
        sonar_m: 0.005,
    };
    let config = SimConfig {
        noise,
        seed: 7,
        ..SimConfig::default()
    };
    let robot = nao();
    let a = trace(&mut World::new(&robot, config.clone()).unwrap());
    let b = trace(&mut World::new(&robot, config.clone()).unwrap());
    assert_eq!(a, b);
    let c = trace(&mut World::new(&robot, SimConfig { seed: 8, ..config }).unwrap());
    assert_ne!(a, c, "another noise seed must give another trace");
}

#[test]
fn snapshot_restore_and_reset_round_trip_exactly() {
    let noise = SensorNoise {
        fsr_n: 0.1,
        ..SensorNoise::default()
    };
    let mut w = World::new(
        &nao(),
        SimConfig {
            noise,
            ..SimConfig::default()
        },
    )
    .unwrap();
    w.run_for(0.3).unwrap();
    let snap = w.snapshot();
    let first = trace(&mut w);
    w.restore(&snap);
    let second = trace(&mut w);
    assert_eq!(first, second);

    w.reset();
    assert_eq!(w.time(), 0.0);
    let after_reset = trace(&mut w);
    w.reset();
    assert_eq!(trace(&mut w), after_reset);
}

#[test]
fn a_frozen_world_thaws_bit_for_bit_into_itself_or_a_world_built_alike() {
    let config = SimConfig {
        noise: SensorNoise {
            fsr_n: 0.1,
            imu_angle_rad: 0.002,
            ..SensorNoise::default()
        },
        ..SimConfig::default()
    };
    let reading = |w: &mut World| {
        let s = w.sense();
        let mut out: Vec<u64> = s.joints.as_slice().iter().map(|v| v.to_bits()).collect();
        out.extend(s.fsr.iter().flat_map(|f| f.0).map(f64::to_bits));
        out.extend(s.imu.gyro.map(f64::to_bits));
        out.extend([s.imu.angle_x, s.imu.angle_y, s.imu.yaw].map(f64::to_bits));
        out.extend(w.ground_truth().torso_pos.map(f64::to_bits));
        out
    };
    let mut w = World::new(&nao(), config.clone()).unwrap();
    let goal = stand_with(&w, &[(joint("LKneePitch"), 8.0)]);
    w.set_targets_clamped(&goal);
    w.run_for(0.3).unwrap();
    let frozen = w.freeze();
    // What the sensors read right after the step that reached the state, and on.
    let first = (reading(&mut w), trace(&mut w));
    w.thaw(&frozen);
    assert_eq!((reading(&mut w), trace(&mut w)), first);
    let mut other = World::new(&nao(), config).unwrap();
    other.thaw(&frozen);
    assert_eq!((reading(&mut other), trace(&mut other)), first);
    // A snapshot recomputes what the last step had read: right after a restore the
    // contacts and the rate gyro read the state anew.
    w.thaw(&frozen);
    let snap = w.snapshot();
    w.restore(&snap);
    assert_ne!(reading(&mut w), first.0);
}

#[test]
fn a_ramp_goes_on_through_any_step_is_kept_by_a_freeze_and_a_snapshot_and_ended_by_targets() {
    let knee = joint("LKneePitch");
    let mut w = world();
    let goal = stand_with(&w, &[(knee, 10.0)]);
    let from = w.targets()[knee];
    // 0.1 s of steps, taken by any call: the target moves a share a step, then holds.
    let steps = w.set_targets_ramped(&goal, 0.1);
    assert_eq!(steps, w.config().steps_near(0.1));
    let mut seen = Vec::new();
    for _ in 0..steps + 5 {
        w.step().unwrap();
        seen.push(w.targets()[knee]);
    }
    for (k, t) in seen.iter().enumerate() {
        let share = ((k + 1) as f64 / steps as f64).min(1.0);
        assert!(
            (t - (from + share * (goal[knee] - from))).abs() < 1e-12,
            "{k}: {t}"
        );
    }
    // As World::ramp_targets, bit for bit.
    let mut other = world();
    other.ramp_targets(&goal, 0.1).unwrap();
    other.step_n(5).unwrap();
    assert_eq!(trace(&mut other), trace(&mut w));
    // Half way: a freeze and a snapshot carry the rest of the ramp.
    w.reset();
    w.set_targets_ramped(&goal, 0.1);
    w.step_n(steps / 2).unwrap();
    let (frozen, snap) = (w.freeze(), w.snapshot());
    w.step_n(steps).unwrap();
    let end = w.targets()[knee];
    assert_eq!(end, goal[knee]);
    w.thaw(&frozen);
    assert!(w.targets()[knee] < end);
    w.step_n(steps).unwrap();
    assert_eq!(w.targets()[knee], end);
    w.restore(&snap);
    w.step_n(steps).unwrap();
    assert_eq!(w.targets()[knee], end);
    // Targets set, or a reset, end it where it is.
    for stop in [0, 1] {
        w.restore(&snap);
        let there = w.targets()[knee];
        if stop == 0 {
            let now = w.targets();
            w.set_targets_clamped(&now);
        } else {
            w.reset();
        }
        let held = w.targets()[knee];
        w.step_n(steps).unwrap();
        assert_eq!(w.targets()[knee], held);
        assert_eq!(held, if stop == 0 { there } else { from });
    }
}

/// Time for `joint` to cover 63 % of a step of `step_deg` from the current target.
fn rise_time(w: &mut World, joint: gait_robot::JointId, step_deg: f64) -> f64 {
    let q0 = w.sense().joints[joint];
    let goal = w.targets()[joint] + step_deg.to_radians();
    w.set_target(joint, goal).unwrap();
    let target = q0 + 0.63 * (goal - q0);
    let t0 = w.time();
    for _ in 0..500 {
        w.step().unwrap();
        let q = w.sense().joints[joint];
        if (q - target) * step_deg.signum() >= 0.0 {
            return w.time() - t0;
        }
    }
    panic!("{joint} never reached 63 % of a {step_deg} deg step");
}

#[test]
fn servo_step_reaches_63_percent_in_about_80_ms() {
    // On the stand (feet in the air) so that each servo moves its own link, not the
    // closed chain of a standing robot.
    let mut w = world();
    for (joint, step) in [
        (joint("HeadYaw"), 20.0),
        (joint("LShoulderPitch"), 10.0),
        (joint("RElbowRoll"), 10.0),
        (joint("LHipYawPitch"), -5.0),
        (joint("LHipRoll"), 5.0),
        (joint("RHipPitch"), -5.0),
        (joint("LKneePitch"), 5.0),
        (joint("RAnklePitch"), -3.0),
        (joint("LAnkleRoll"), 3.0),
        (joint("LHand"), 20.0),
    ] {
        w.reset();
        w.set_on_stand(true).unwrap();
        w.run_for(1.0).unwrap();
        let t = rise_time(&mut w, joint, step);
        assert!((0.06..=0.10).contains(&t), "{joint}: 63 % after {:.3} s", t);
    }
}

#[test]
fn hip_yaw_pitch_joints_move_together() {
    let mut w = world();
    let goal = stand_with(&w, &[(joint("LHipYawPitch"), -10.0)]);
    ramp_to(&mut w, &goal, 0.3);
    w.run_for(0.5).unwrap();
    let q = w.sense().joints;
    assert!((q[joint("LHipYawPitch")] - q[joint("RHipYawPitch")]).abs() < 0.2f64.to_radians());
    assert!(q[joint("LHipYawPitch")].to_degrees() < -8.0);
}

#[test]
fn checked_target_refuses_values_outside_the_range() {
    let mut w = world();
    let err = w.set_target(joint("LKneePitch"), 3.0).unwrap_err();
    assert!(
        matches!(
            err,
            SimError::TargetOutOfRange { ref joint, .. } if joint == "LKneePitch"
        ),
        "{err}"
    );
    assert!(err.to_string().contains("171.887"), "{err}");
}

#[test]
fn impossible_settings_are_refused_by_name() {
    let robot = nao();
    for (config, field) in [
        (
            SimConfig {
                timestep_s: 0.0,
                ..SimConfig::default()
            },
            "timestep_s",
        ),
        (
            SimConfig {
                wall_distance_m: f64::NAN,
                ..SimConfig::default()
            },
            "wall_distance_m",
        ),
        (
            SimConfig {
                noise: SensorNoise {
                    fsr_n: -1.0,
                    ..SensorNoise::default()
                },
                ..SimConfig::default()
            },
            "noise.fsr_n",
        ),
    ] {
        let err = World::new(&robot, config).err().expect("refused");
        assert!(err.to_string().contains(field), "{err}");
    }
    let err = SimConfig::default()
        .steps_per(0.101, "action_time_s")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("action_time_s") && err.contains("0.101") && err.contains("0.002"),
        "{err}"
    );
}

#[test]
fn a_model_the_engine_refuses_is_an_error_naming_the_file() {
    let root = tempfile::Builder::new()
        .prefix("gait-sim-badmodel-")
        .tempdir()
        .unwrap();
    let dir = root.path();
    let src = common::nao_toml();
    std::fs::copy(&src, dir.join("nao.toml")).unwrap();
    let xml = std::fs::read_to_string(src.with_file_name("nao.xml")).unwrap();
    // Well-formed XML that MuJoCo rejects: a negative mass.
    std::fs::write(
        dir.join("nao.xml"),
        xml.replacen("mass=\"1.04956\"", "mass=\"-1\"", 1),
    )
    .unwrap();
    let robot = gait_robot::RobotModel::load(dir.join("nao.toml")).unwrap();
    let err = World::new(&robot, SimConfig::default())
        .err()
        .expect("refused")
        .to_string();
    assert!(err.contains("nao.xml"), "{err}");
}

/// The wall's distance from the feet by ground truth, metres.
fn wall_from_feet_truth(w: &World) -> f64 {
    let feet = w.ground_truth().foot_pos;
    w.config().wall_distance_m - (feet[0][0] + feet[1][0]) / 2.0
}

#[test]
fn sonars_referred_to_the_feet_by_kinematics_ignore_a_bow() {
    let mut w = world();
    let s = w.sense();
    let raw_start = (s.sonar[0] + s.sonar[1]) / 2.0;
    let lead_start = w.sonar_lead_over_feet_m(&s);
    // Standing, the chest is ahead of the feet and the estimate is the truth within the
    // sonars' 1 cm resolution.
    assert!(lead_start > 0.0, "sonars {lead_start} m ahead of the feet");
    let truth = wall_from_feet_truth(&w);
    assert!((raw_start + lead_start - truth).abs() <= 0.011);
    // A bow at the hips and ankles moves the chest toward the wall, not the feet.
    let bow = stand_with(
        &w,
        &[
            (joint("LHipPitch"), -20.0),
            (joint("RHipPitch"), -20.0),
            (joint("LAnklePitch"), -5.0),
            (joint("RAnklePitch"), -5.0),
        ],
    );
    ramp_to(&mut w, &bow, 0.5);
    w.run_for(1.0).unwrap();
    assert!(!w.ground_truth().fell);
    let s = w.sense();
    let raw = (s.sonar[0] + s.sonar[1]) / 2.0;
    let lead = w.sonar_lead_over_feet_m(&s);
    assert!(
        raw_start - raw >= 0.03,
        "the bow brings the chest {} m closer",
        raw_start - raw
    );
    assert!(
        ((raw + lead) - (raw_start + lead_start)).abs() <= 0.011,
        "from the feet: {} m before, {} m bowed",
        raw_start + lead_start,
        raw + lead
    );
    assert!((raw + lead - wall_from_feet_truth(&w)).abs() <= 0.011);
}

#[test]
fn servo_stiffness_scales_every_servo_and_one_keeps_the_model() {
    let robot = nao();
    let at = |k: f64| {
        World::new(
            &robot,
            SimConfig {
                servo_stiffness_scale: k,
                ..SimConfig::default()
            },
        )
        .unwrap()
    };
    let (one, stiffer) = (at(1.0), at(1.1));
    for name in ["LKneePitch", "RHipYawPitch", "LShoulderPitch", "RHand"] {
        let j = joint(name);
        let (a, b) = (
            one.servo_stiffness(j).unwrap(),
            stiffer.servo_stiffness(j).unwrap(),
        );
        assert!((b - 1.1 * a).abs() < 1e-9, "{name}: {a} -> {b}");
    }
    // The data sheet's leg servo, as the MJCF writes it.
    assert_eq!(one.servo_stiffness(joint("LKneePitch")), Some(60.0));
    let err = World::new(
        &robot,
        SimConfig {
            servo_stiffness_scale: 3.0,
            ..SimConfig::default()
        },
    )
    .err()
    .unwrap();
    assert!(err.to_string().contains("servo_stiffness_scale"), "{err}");
}
