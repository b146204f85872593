//! The robot standing: stability, weight on the FSRs, symmetry and ZMP signs.

use crate::common;

use common::{joint, ramp_to, stand_with, world};
use gait_robot::zmp_from_fsr;

#[test]
fn stands_ten_seconds_in_stand_init() {
    let mut w = world();
    let mut max_tilt: f64 = 0.0;
    for _ in 0..100 {
        w.run_for(0.1).unwrap();
        let t = w.ground_truth();
        assert!(!t.fell, "fell at t = {:.2} s", w.time());
        max_tilt = max_tilt.max(t.tilt);
        let imu = w.sense().imu;
        assert!(imu.angle_x.abs() < 5f64.to_radians() && imu.angle_y.abs() < 5f64.to_radians());
    }
    assert!(
        max_tilt < 5f64.to_radians(),
        "torso tilt reached {:.2} deg",
        max_tilt.to_degrees()
    );
    assert!((w.time() - 10.0).abs() < 1e-9);
}

#[test]
fn fsr_sum_equals_the_robot_weight() {
    let mut w = world();
    w.run_for(2.0).unwrap();
    let s = w.sense();
    let weight = w.robot_mass_kg() * 9.81;
    let err = (s.fsr_total() - weight).abs() / weight;
    assert!(
        err < 0.02,
        "FSR sum {:.2} N vs m g {:.2} N",
        s.fsr_total(),
        weight
    );
    // The data sheet's V5 robot: 5.305 kg (sum of the U5 links, plus 2 g of gripper bodies).
    assert!(
        (w.robot_mass_kg() - 5.307).abs() < 0.005,
        "mass {}",
        w.robot_mass_kg()
    );
}

#[test]
fn symmetric_stance_gives_mirror_symmetric_zmps() {
    let mut w = world();
    w.run_for(2.0).unwrap();
    let s = w.sense();
    let [l, r] = [s.zmp[0].unwrap(), s.zmp[1].unwrap()];
    // Mirroring flips x (across the foot), keeps y (along it).
    assert!(
        (l[0] + r[0]).abs() < 1e-3,
        "x: left {:.4} m, right {:.4} m",
        l[0],
        r[0]
    );
    assert!(
        (l[1] - r[1]).abs() < 1e-3,
        "y: left {:.4} m, right {:.4} m",
        l[1],
        r[1]
    );
}

#[test]
fn pitching_both_ankles_forward_moves_both_zmps_forward() {
    let mut w = world();
    w.run_for(1.0).unwrap();
    let before = w.sense().zmp.map(|z| z.unwrap()[1]);
    // AnklePitch more negative turns the shank forward over the foot: the body leans forward.
    let goal = stand_with(
        &w,
        &[(joint("LAnklePitch"), -5.0), (joint("RAnklePitch"), -5.0)],
    );
    ramp_to(&mut w, &goal, 0.5);
    w.run_for(1.0).unwrap();
    let after = w.sense().zmp.map(|z| z.unwrap()[1]);
    for k in 0..2 {
        assert!(
            after[k] > before[k] + 0.005,
            "foot {k}: y {:.4} -> {:.4} m",
            before[k],
            after[k]
        );
    }
    assert!(!w.ground_truth().fell);
}

#[test]
fn leaning_on_one_leg_empties_the_other_foot() {
    let mut w = world();
    w.run_for(0.5).unwrap();
    // Shift the pelvis over the left foot (ankle rolls +, hip rolls - keep the torso upright),
    // then lift the right foot by bending its knee.
    let lean = stand_with(
        &w,
        &[
            (joint("LAnkleRoll"), 18.0),
            (joint("RAnkleRoll"), 18.0),
            (joint("LHipRoll"), -18.0),
            (joint("RHipRoll"), -18.0),
        ],
    );
    ramp_to(&mut w, &lean, 1.0);
    let mut lift = lean;
    lift[joint("RHipPitch")] -= 15f64.to_radians();
    lift[joint("RKneePitch")] += 30f64.to_radians();
    lift[joint("RAnklePitch")] -= 15f64.to_radians();
    ramp_to(&mut w, &lift, 1.0);
    w.run_for(1.0).unwrap();
    let s = w.sense();
    let weight = w.robot_mass_kg() * 9.81;
    assert!(
        s.fsr[1].total() < 0.5,
        "right foot still carries {:.2} N",
        s.fsr[1].total()
    );
    assert!(
        (s.fsr[0].total() - weight).abs() / weight < 0.05,
        "left foot {:.2} N",
        s.fsr[0].total()
    );
    assert!(s.zmp[1].is_none());
    assert!(!w.ground_truth().fell);
}

#[test]
fn eq_1_2_matches_the_engine_centre_of_pressure() {
    let mut w = world();
    let layout = w.robot().fsr;
    for offsets in [
        vec![],
        vec![(joint("LAnklePitch"), -4.0), (joint("RAnklePitch"), -4.0)],
        vec![(joint("LAnklePitch"), 3.0)],
    ] {
        w.reset();
        let goal = stand_with(&w, &offsets);
        ramp_to(&mut w, &goal, 0.4);
        w.run_for(0.6).unwrap();
        let s = w.sense();
        let truth = w.ground_truth();
        for (k, layout) in layout.iter().enumerate() {
            let (cop, _) = truth.foot_cop[k].unwrap();
            let c = layout.centre();
            let inside = (cop[0] - c[0]).abs() < layout.row_spacing() / 2.0
                && (cop[1] - c[1]).abs() < layout.column_spacing() / 2.0;
            assert!(
                inside,
                "case {offsets:?} foot {k}: CoP {cop:?} left the sensor rectangle"
            );
            let zmp = zmp_from_fsr(&s.fsr[k], layout, 1.0).unwrap();
            // eq. 1-2 frame: x across (right +), y along (front +), from the rectangle centre.
            let engine = [-(cop[1] - c[1]), cop[0] - c[0]];
            let err = ((zmp[0] - engine[0]).powi(2) + (zmp[1] - engine[1]).powi(2)).sqrt();
            assert!(
                err < 0.003,
                "case {offsets:?} foot {k}: eq.1-2 {zmp:?} vs engine {engine:?}"
            );
        }
    }
}
