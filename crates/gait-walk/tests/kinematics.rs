//! Inverse kinematics against forward kinematics.

use gait_robot::{HipYawAxis, Side};
use gait_walk::frame::{Pose, angle_between, norm, rot_z, sub};
use gait_walk::kinematics::{
    LegAngles, LegGeometry, forward, inverse, inverse_with_hyp, solve_legs,
};
use proptest::prelude::*;

/// The NAO H25 V4-V6 leg, data sheet section 1.1 (as `robots/nao/nao.toml` holds it).
const G: LegGeometry = LegGeometry {
    hip_offset_z: 0.085,
    hip_offset_y: 0.050,
    thigh: 0.100,
    tibia: 0.1029,
    foot_height: 0.04519,
    hip_yaw_axis: HipYawAxis::Tilted45,
};

#[test]
fn the_nao_file_holds_the_data_sheet_leg() {
    let nao = gait_robot::RobotModel::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"),
    )
    .unwrap();
    assert_eq!(nao.leg_geometry, G);
}

fn stand_init() -> LegAngles {
    LegAngles {
        hip_pitch: (-20f64).to_radians(),
        knee_pitch: 50f64.to_radians(),
        ankle_pitch: (-30f64).to_radians(),
        ..Default::default()
    }
}

#[test]
fn stand_init_sole_is_flat_below_the_hip() {
    // Hand computation: z = -0.085 - 0.1 cos 20° - 0.1029 cos 30° - 0.04519,
    // x = 0.1 sin 20° - 0.1029 sin 30°.
    let want_z =
        -0.085 - 0.1 * 20f64.to_radians().cos() - 0.1029 * 30f64.to_radians().cos() - 0.04519;
    let want_x = 0.1 * 20f64.to_radians().sin() - 0.1029 * 0.5;
    for (side, y) in [(Side::Left, 0.05), (Side::Right, -0.05)] {
        let sole = forward(&G, side, &stand_init());
        assert!(
            (sole.position[0] - want_x).abs() < 1e-12,
            "{:?}",
            sole.position
        );
        assert!((sole.position[1] - y).abs() < 1e-12);
        assert!((sole.position[2] - want_z).abs() < 1e-12);
        assert!(angle_between(&sole.rotation, &gait_walk::frame::IDENTITY) < 1e-12);
    }
}

#[test]
fn hip_yaw_pitch_turns_the_feet_mirror_symmetrically() {
    let q = LegAngles {
        hip_yaw_pitch: -0.4,
        ..stand_init()
    };
    let l = forward(&G, Side::Left, &q);
    let r = forward(&G, Side::Right, &q);
    // Negative HipYawPitch turns the left foot outward (yaw > 0) and the right one too.
    assert!(l.yaw() > 0.1 && r.yaw() < -0.1, "{} {}", l.yaw(), r.yaw());
    assert!((l.yaw() + r.yaw()).abs() < 1e-12);
    assert!((l.position[1] + r.position[1]).abs() < 1e-12);
}

fn leg_angles() -> impl Strategy<Value = LegAngles> {
    // Inside the joint ranges, knee away from straight (a singular, non-unique pose).
    (
        -0.6..0.3f64,
        -0.3..0.3f64,
        -1.0..0.3f64,
        0.3..1.8f64,
        -0.9..0.6f64,
        -0.3..0.3f64,
    )
        .prop_map(|(a, b, c, d, e, f)| LegAngles {
            hip_yaw_pitch: a,
            hip_roll: b,
            hip_pitch: c,
            knee_pitch: d,
            ankle_pitch: e,
            ankle_roll: f,
        })
}

fn assert_same_pose(a: &Pose, b: &Pose) -> Result<(), TestCaseError> {
    let dp = norm(&sub(&a.position, &b.position));
    prop_assert!(dp < 1e-4, "position off by {dp} m");
    let dr = angle_between(&a.rotation, &b.rotation);
    prop_assert!(dr < 1e-6, "orientation off by {dr} rad");
    Ok(())
}

proptest! {
    #[test]
    fn six_d_inverse_round_trips(q in leg_angles(), left in any::<bool>()) {
        let side = if left { Side::Left } else { Side::Right };
        let target = forward(&G, side, &q);
        let sol = inverse(&G, side, &target);
        prop_assert!(sol.reachable);
        assert_same_pose(&forward(&G, side, &sol.angles), &target)?;
    }

    #[test]
    fn fixed_hip_yaw_pitch_round_trips(q in leg_angles(), left in any::<bool>()) {
        let side = if left { Side::Left } else { Side::Right };
        let target = forward(&G, side, &q);
        let sol = inverse_with_hyp(&G, side, q.hip_yaw_pitch, &target);
        assert_same_pose(&forward(&G, side, &sol.angles), &target)?;
    }

    #[test]
    fn walking_feet_with_yaw_share_one_hip_yaw_pitch(
        x in -0.06..0.06f64, dx in -0.06..0.06f64, z in -0.27..-0.22f64,
        lift in 0.0..0.03f64, yaw in -0.175..0.175f64, dy in -0.01..0.01f64,
    ) {
        // Feet turned symmetrically about the torso, as the engine plans them; at most
        // MaxStepTheta (0.349 rad) between the feet.
        let l = Pose { position: [x, 0.05 + dy, z], rotation: rot_z(yaw) };
        let r = Pose { position: [x + dx, -0.05 + dy, z + lift], rotation: rot_z(-yaw) };
        let s = solve_legs(&G, true, &l, &r);
        prop_assert_eq!(s.left.angles.hip_yaw_pitch, s.right.angles.hip_yaw_pitch);
        // Positions are met exactly.
        for (side, sol, target) in [(Side::Left, s.left, l), (Side::Right, s.right, r)] {
            let got = forward(&G, side, &sol.angles);
            let dp = norm(&sub(&got.position, &target.position));
            prop_assert!(dp < 1e-4, "{side:?} off by {dp} m");
            // The sole stays flat: its z axis is the target's.
            prop_assert!((got.rotation[2][2] - 1.0).abs() < 1e-9);
        }
        // Orientation error small (exact only when both feet are at mirrored spots):
        // below 3 degrees for these poses.
        prop_assert!(s.yaw_error[0] < 0.05 && s.yaw_error[1] < 0.05, "{:?}", s.yaw_error);
    }

    #[test]
    fn straight_feet_need_no_hip_yaw_pitch(
        x in -0.06..0.06f64, dx in -0.06..0.06f64, z in -0.27..-0.22f64,
        lift in 0.0..0.03f64, dy in -0.01..0.01f64,
    ) {
        let l = Pose { position: [x, 0.05 + dy, z], rotation: rot_z(0.0) };
        let r = Pose { position: [x + dx, -0.05 + dy, z + lift], rotation: rot_z(0.0) };
        let s = solve_legs(&G, true, &l, &r);
        prop_assert!(s.left.angles.hip_yaw_pitch.abs() < 1e-9);
        // 1e-6: `angle_between` goes through acos, good to about 1e-8 near zero.
        prop_assert!(s.yaw_error[0] < 1e-6 && s.yaw_error[1] < 1e-6, "{:?}", s.yaw_error);
    }
}

/// The ROBOTIS OP3 leg (as `robots/op3/op3.toml` holds it): a vertical hip yaw.
const OP3: LegGeometry = LegGeometry {
    hip_offset_z: 0.0285,
    hip_offset_y: 0.035,
    thigh: 0.11015,
    tibia: 0.11,
    foot_height: 0.0305,
    hip_yaw_axis: HipYawAxis::Vertical,
};

#[test]
fn a_vertical_hip_yaw_turns_the_foot_about_z_alone() {
    let q = LegAngles {
        hip_yaw_pitch: 0.3,
        ..Default::default()
    };
    for side in [Side::Left, Side::Right] {
        let straight = forward(&OP3, side, &LegAngles::default());
        let turned = forward(&OP3, side, &q);
        // Straight down from the hip, the turn moves nothing but the foot's yaw.
        assert!(norm(&sub(&turned.position, &straight.position)) < 1e-12);
        assert!(angle_between(&turned.rotation, &rot_z(0.3)) < 1e-9);
        let want = [
            0.0,
            if side == Side::Left { 0.035 } else { -0.035 },
            -0.27915,
        ];
        assert!(
            norm(&sub(&straight.position, &want)) < 1e-12,
            "{:?}",
            straight.position
        );
    }
}

proptest! {
    #[test]
    fn a_vertical_hip_yaw_leg_round_trips(q in leg_angles(), left in any::<bool>()) {
        let side = if left { Side::Left } else { Side::Right };
        let target = forward(&OP3, side, &q);
        let sol = inverse(&OP3, side, &target);
        prop_assert!(sol.reachable);
        assert_same_pose(&forward(&OP3, side, &sol.angles), &target)?;
    }

    #[test]
    fn legs_with_their_own_hip_yaws_meet_both_feet_exactly(
        x in -0.05..0.05f64, dx in -0.05..0.05f64, z in -0.24..-0.2f64,
        lift in 0.0..0.03f64, yl in -0.3..0.3f64, yr in -0.3..0.3f64,
    ) {
        // Feet turned independently: no shared motor, so each leg meets its foot in full.
        let l = Pose { position: [x, 0.035, z], rotation: rot_z(yl) };
        let r = Pose { position: [x + dx, -0.035, z + lift], rotation: rot_z(yr) };
        let s = solve_legs(&OP3, false, &l, &r);
        for (side, sol, target) in [(Side::Left, s.left, l), (Side::Right, s.right, r)] {
            assert_same_pose(&forward(&OP3, side, &sol.angles), &target)?;
            prop_assert!(sol.reachable);
        }
        prop_assert!(s.yaw_error[0] < 1e-6 && s.yaw_error[1] < 1e-6, "{:?}", s.yaw_error);
    }
}

#[test]
fn the_op3_file_holds_the_data_sheet_leg() {
    let op3 = gait_robot::RobotModel::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/op3/op3.toml"),
    )
    .unwrap();
    assert_eq!(op3.leg_geometry, OP3);
}
