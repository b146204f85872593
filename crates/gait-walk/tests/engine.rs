//! The engine end to end on the NAO's robot description (no physics).

use gait_robot::{JointId, RobotModel, Side};
use gait_walk::frame::{norm, sub};
use gait_walk::kinematics::{LegAngles, forward};
use gait_walk::stabilizer::FootPressure;
use gait_walk::{Measured, Phase, WalkCommand, WalkEngine, WalkSettings, WalkTick};

/// The shipped NAO's joint named `name`.
fn joint(name: &str) -> JointId {
    robot().joint(name).unwrap()
}

fn robot() -> RobotModel {
    RobotModel::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/nao/nao.toml"
    ))
    .expect("robot loads")
}

/// Runs a command to the end, plus one second of standing still.
fn run(settings: WalkSettings, cmd: WalkCommand) -> (WalkEngine, Vec<WalkTick>) {
    let mut e = WalkEngine::new(settings, &robot()).unwrap();
    let mut ticks = vec![e.tick(None)];
    e.command(cmd).unwrap();
    while e.phase() != Phase::Stopped {
        ticks.push(e.tick(None));
        assert!(ticks.len() < 100_000, "never stops");
    }
    for _ in 0..100 {
        ticks.push(e.tick(None));
    }
    (e, ticks)
}

/// How far the model ZMP lies outside the box around the soles of the feet on the
/// floor, metres (0 inside). The soles of `robots/nao/nao.mjcf`: x from -50 to +105 mm
/// of the ankle, y from -38 to +50 mm (the outer side is wider). For straight walking
/// with parallel feet the box is the support polygon.
fn outside_support(t: &WalkTick) -> f64 {
    let down: Vec<_> = t
        .feet
        .iter()
        .filter(|f| !f.swinging && f.height_m == 0.0)
        .collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for f in &down {
        let (inner, outer) = (0.038, 0.050);
        let (y_lo, y_hi) = if f.place.y > 0.0 {
            (inner, outer)
        } else {
            (outer, inner)
        };
        lo = [lo[0].min(f.place.x - 0.050), lo[1].min(f.place.y - y_lo)];
        hi = [hi[0].max(f.place.x + 0.105), hi[1].max(f.place.y + y_hi)];
    }
    let [x, y] = t.zmp_model;
    (lo[0] - x)
        .max(x - hi[0])
        .max(lo[1] - y)
        .max(y - hi[1])
        .max(0.0)
}

#[test]
fn cart_table_zmp_stays_on_the_soles_and_tracks_the_steady_plan_within_7_mm() {
    for (name, s) in [
        ("normal", WalkSettings::normal()),
        ("fast", WalkSettings::fast()),
    ] {
        let first_lift =
            s.transition_s + s.start_double_support_s + s.double_support_ratio * s.step_period_s;
        let (_, ticks) = run(s.clone(), WalkCommand::Distance(1.0));
        let moving: Vec<&WalkTick> = ticks
            .iter()
            .filter(|t| matches!(t.phase, Phase::Transition | Phase::Walking))
            .collect();
        assert!(moving.len() > 500);
        // The short start (0.2 s before the first weight shift) makes the preview
        // swing the ZMP well past the reference; it must still stay on the soles.
        let out = moving
            .iter()
            .map(|t| outside_support(t))
            .fold(0.0, f64::max);
        assert!(
            out == 0.0,
            "{name}: model ZMP {:.1} mm off the soles",
            out * 1e3
        );
        // After the first step the reference is tracked closely.
        let err = moving
            .iter()
            .filter(|t| t.time_s > first_lift + s.step_period_s)
            .map(|t| (t.zmp_model[0] - t.zmp_ref[0]).hypot(t.zmp_model[1] - t.zmp_ref[1]))
            .fold(0.0, f64::max);
        eprintln!("{name}: max steady ZMP tracking error {:.2} mm", err * 1e3);
        assert!(err < 0.007, "{name}: {err} m");
    }
}

#[test]
fn starts_at_stand_init_and_walks_the_distance() {
    let r = robot();
    let s = WalkSettings::normal();
    let (e, ticks) = run(s.clone(), WalkCommand::Distance(0.08));
    assert_eq!(ticks[0].phase, Phase::Standing);
    assert_eq!(ticks[0].joints, r.stand_init);
    assert_eq!(ticks[1].phase, Phase::Transition);
    // The first transition tick is still StandInit (to IK precision).
    for j in r.joints.ids() {
        assert!(
            (ticks[1].joints[j] - r.stand_init[j]).abs() < 1e-9,
            "{}",
            r.joint_name(j)
        );
    }
    let last = ticks.last().unwrap();
    assert_eq!(last.phase, Phase::Stopped);
    for f in &last.feet {
        assert!((f.place.x - 0.08).abs() < 1e-12 && f.height_m == 0.0);
    }
    assert!(
        (last.feet[0].place.y - 0.05).abs() < 1e-9 && (last.feet[1].place.y + 0.05).abs() < 1e-9
    );
    // The CoM settles above the middle of the feet's ZMP points.
    assert!((last.com[0] - (0.08 + 0.02)).abs() < 1e-3, "{:?}", last.com);
    assert!(last.com[1].abs() < 1e-3);
    // 2 advancing steps + closing step, start and end double support.
    let plan = e.plan().unwrap();
    assert_eq!(plan.steps.len(), 3);
    let want = s.start_double_support_s + 3.0 * s.step_period_s + s.end_double_support_s;
    assert!((plan.duration() - want).abs() < 1e-12);
    assert!((plan.distance() - 0.08).abs() < 1e-12);
}

#[test]
fn transition_reaches_the_walking_posture_smoothly() {
    let s = WalkSettings::normal();
    let (_, ticks) = run(s.clone(), WalkCommand::Distance(0.08));
    let first_walk = ticks
        .iter()
        .position(|t| t.phase == Phase::Walking)
        .unwrap();
    // The transition's ticks, after the one standing tick.
    let transition_ticks = (s.transition_s / s.dt_s).round() as usize;
    assert_eq!(first_walk, 1 + transition_ticks);
    let w = &ticks[first_walk];
    assert!((w.torso.position[2] - s.torso_height_m).abs() < 1e-12);
    // The CoM is near the middle of the feet's FSR centres, and the preview has begun
    // the sideways swing towards the first support foot (the left one).
    assert!((w.com[0] - s.zmp_offset_x_m).abs() < 2e-3, "{:?}", w.com);
    assert!(w.com[1] > 0.0 && w.com[1] < 0.02, "{:?}", w.com);
    // StandInit torso height from the leg geometry: about 0.313 m.
    assert!((ticks[0].torso.position[2] - 0.3133).abs() < 1e-4);
    let mut worst = 0.0f64;
    for (a, b) in ticks[..=first_walk + 1]
        .iter()
        .zip(&ticks[1..=first_walk + 1])
    {
        worst = worst.max(
            sub(&a.torso.position, &b.torso.position)
                .iter()
                .map(|d| d.abs())
                .fold(0.0, f64::max),
        );
    }
    // About 9 mm of minimum-jerk motion: its peak speed is 1.875 times the mean, so
    // no tick moves more than that share of the whole (a jump would move all of it).
    let total = norm(&sub(&ticks[0].torso.position, &w.torso.position));
    assert!(
        worst < 1.9 * total / transition_ticks as f64 + 1e-6,
        "{worst} m per tick of {total} m"
    );
}

#[test]
fn targets_stay_in_range_with_one_hip_yaw_pitch_and_legal_speeds() {
    let r = robot();
    for s in [WalkSettings::normal(), WalkSettings::fast()] {
        let dt = s.dt_s;
        let (_, ticks) = run(s, WalkCommand::Distance(0.5));
        let mut fastest = [0.0f64; 2];
        for (a, b) in ticks.iter().zip(&ticks[1..]) {
            assert!(
                b.clamped.is_empty(),
                "clamped {:?} at {}",
                b.clamped,
                b.time_s
            );
            assert!(b.reachable, "unreachable at {}", b.time_s);
            assert_eq!(
                b.joints[joint("LHipYawPitch")],
                b.joints[joint("RHipYawPitch")]
            );
            for j in r.joints.ids() {
                let [lo, hi] = r.joint_range[j];
                assert!(b.joints[j] >= lo && b.joints[j] <= hi);
                let name = r.joint_name(j);
                let k = usize::from(!name.ends_with("Pitch") || name.ends_with("YawPitch"));
                fastest[k] = fastest[k].max((b.joints[j] - a.joints[j]).abs() / dt);
            }
        }
        eprintln!(
            "fastest target speed: pitch joints {:.2}, others {:.2} rad/s",
            fastest[0], fastest[1]
        );
        // Rated speeds (data sheet §2.1, URDF): 6.40 rad/s for HipPitch, KneePitch and
        // AnklePitch; 4.16 rad/s for HipYawPitch and the roll joints.
        assert!(fastest[0] < 6.40 && fastest[1] < 4.16, "{fastest:?} rad/s");
    }
}

#[test]
fn legs_put_the_soles_where_the_plan_says() {
    let (_, ticks) = run(WalkSettings::fast(), WalkCommand::Distance(0.3));
    let r = robot();
    let g = r.leg_geometry;
    let mut lifted = 0.0f64;
    for t in ticks.iter().filter(|t| t.phase == Phase::Walking) {
        for (i, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            let got = forward(&g, side, &LegAngles::from_joints(&t.joints, r.leg(side)));
            let f = &t.feet[i];
            let want = t
                .torso
                .inverse()
                .compose(&gait_walk::frame::Pose::from_xyz_yaw(
                    [f.place.x, f.place.y, f.height_m],
                    f.place.yaw,
                ));
            assert!(
                norm(&sub(&got.position, &want.position)) < 1e-4,
                "{side:?} at {}",
                t.time_s
            );
            lifted = lifted.max(f.height_m);
        }
    }
    assert!((lifted - 0.02).abs() < 1e-3, "peak swing height {lifted}");
}

#[test]
fn steady_speed_is_step_length_per_period() {
    for s in [WalkSettings::normal(), WalkSettings::fast()] {
        let (period, want) = (s.step_period_s, s.expected_speed());
        let (e, ticks) = run(s, WalkCommand::Distance(1.0));
        assert_eq!(e.expected_speed(), want);
        // CoM advance over two periods in the middle of the walk.
        let walking: Vec<&WalkTick> = ticks.iter().filter(|t| t.phase == Phase::Walking).collect();
        let n = (2.0 * period / e.dt()).round() as usize;
        let mid = walking.len() / 2;
        let v = (walking[mid + n].com[0] - walking[mid].com[0]) / (2.0 * period);
        eprintln!("steady CoM speed {v:.4} m/s, planned {want:.4} m/s");
        assert!((v - want).abs() < 0.002, "{v} vs {want}");
    }
}

#[test]
fn duration_command_fits_and_bad_commands_are_refused() {
    let mut e = WalkEngine::new(WalkSettings::normal(), &robot()).unwrap();
    let s = WalkSettings::normal();
    let ends = s.start_double_support_s + s.end_double_support_s;
    // One step and the closing step need two periods.
    assert!(
        e.command(WalkCommand::Duration(ends + 1.9 * s.step_period_s))
            .is_err()
    );
    assert!(e.command(WalkCommand::Distance(-0.1)).is_err());
    let plan = e.command(WalkCommand::Duration(5.0)).unwrap();
    assert!(plan.duration() <= 5.0 && plan.duration() > 5.0 - s.step_period_s);
    assert_eq!(
        plan.steps.len(),
        ((5.0 - ends) / s.step_period_s).floor() as usize
    );
    e.tick(None);
    let err = e
        .command(WalkCommand::Distance(0.1))
        .unwrap_err()
        .to_string();
    assert!(err.contains("under way"), "{err}");
}

#[test]
fn a_second_command_walks_on_from_where_the_first_stopped() {
    let (mut e, _) = run(WalkSettings::normal(), WalkCommand::Distance(0.08));
    let plan = e.command(WalkCommand::Distance(0.04)).unwrap();
    assert!((plan.start[0].x - 0.08).abs() < 1e-12);
    let first = e.tick(None);
    assert_eq!(first.phase, Phase::Walking);
    while e.phase() != Phase::Stopped {
        e.tick(None);
    }
    assert!((e.plan().unwrap().feet_after()[1].x - 0.12).abs() < 1e-12);
}

#[test]
fn stabilizer_is_off_by_default_and_acts_when_enabled() {
    let m = Measured {
        torso_angle_y: 0.05,
        torso_angle_x: -0.02,
        feet: [
            Some(FootPressure {
                cop: [0.05, 0.0],
                force_n: 20.0,
            }),
            None,
        ],
        ..Measured::default()
    };
    let mut runs = Vec::new();
    for enabled in [false, true] {
        let mut s = WalkSettings::normal();
        s.stabilizer.enabled = enabled;
        let mut with = WalkEngine::new(s.clone(), &robot()).unwrap();
        let mut without = WalkEngine::new(s, &robot()).unwrap();
        for e in [&mut with, &mut without] {
            e.command(WalkCommand::Distance(0.08)).unwrap();
        }
        let mut diff = 0.0f64;
        for _ in 0..200 {
            let (a, b) = (with.tick(Some(&m)), without.tick(None));
            diff = diff.max(
                a.joints
                    .ids()
                    .map(|j| (a.joints[j] - b.joints[j]).abs())
                    .fold(0.0, f64::max),
            );
        }
        runs.push(diff);
    }
    assert_eq!(runs[0], 0.0);
    assert!(runs[1] > 0.01, "{runs:?}");
}
