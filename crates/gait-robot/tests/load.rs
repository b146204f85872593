//! Loading the shipped NAO description, and the errors bad files give.

use std::path::{Path, PathBuf};

use gait_robot::{JointId, RobotError, RobotModel};

/// The shipped NAO's joint named `name`.
fn joint(name: &str) -> JointId {
    RobotModel::load(nao_toml()).unwrap().joint(name).unwrap()
}

fn nao_toml() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml")
}

/// Writes a copy of the NAO files into a fresh folder with `edit` applied to the TOML
/// and `edit_xml` to the MJCF, and returns the folder (removed when dropped) and the
/// TOML path.
fn variant(
    name: &str,
    edit: impl Fn(String) -> String,
    edit_xml: impl Fn(String) -> String,
) -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::Builder::new()
        .prefix(&format!("gait-robot-test-{name}-"))
        .tempdir()
        .unwrap();
    let dir = root.path();
    let src = nao_toml();
    let toml = std::fs::read_to_string(&src).unwrap();
    let xml = std::fs::read_to_string(src.with_file_name("nao.xml")).unwrap();
    std::fs::write(dir.join("nao.toml"), edit(toml)).unwrap();
    std::fs::write(dir.join("nao.xml"), edit_xml(xml)).unwrap();
    let toml = dir.join("nao.toml");
    (root, toml)
}

#[test]
fn nao_loads_with_table_1_and_stand_init() {
    let robot = RobotModel::load(nao_toml()).unwrap();
    assert_eq!(robot.controlled.len(), 10);
    assert_eq!(robot.controlled[0].joint, joint("LShoulderPitch"));
    assert!((robot.controlled[3].min.to_degrees() - 45.0).abs() < 1e-9);
    assert!((robot.stand_init[joint("LKneePitch")].to_degrees() - 50.0).abs() < 1e-9);
    // Mirror symmetry of StandInit, by NAOqi's sign rule: L and R joints mirror each
    // other; pitch joints (and the hands) keep their sign, roll and yaw joints change it.
    for j in robot.joints.ids() {
        let name = robot.joint_name(j);
        let Some(rest) = name.strip_prefix('L') else {
            continue;
        };
        let mirror = joint(&format!("R{rest}"));
        let keeps = name.ends_with("Pitch") || name.ends_with("Hand");
        let sign = if keeps { 1.0 } else { -1.0 };
        assert!(
            (robot.stand_init[j] - sign * robot.stand_init[mirror]).abs() < 1e-12,
            "{name}"
        );
        // The file's mirror, its signs from the MJCF axes, follows the same rule.
        let image = robot.mirror.as_ref().unwrap();
        assert_eq!(image.image(j), (mirror, sign), "{name}");
        assert_eq!(image.image(mirror), (j, sign), "{name}");
    }
    let image = robot.mirror.as_ref().unwrap();
    for name in ["HeadYaw", "HeadPitch"] {
        let sign = if name == "HeadYaw" { -1.0 } else { 1.0 };
        assert_eq!(image.image(joint(name)), (joint(name), sign), "{name}");
    }
    // Data sheet: RKneePitch doc range -5.90 .. 121.47 deg.
    let [lo, hi] = robot.joint_range[joint("RKneePitch")];
    assert!((lo.to_degrees() + 5.906).abs() < 0.01 && (hi.to_degrees() - 121.478).abs() < 0.01);
}

#[test]
fn a_mirror_that_is_no_mirror_is_refused_by_its_field() {
    // A joint in two pairs.
    let (_dir, p) = variant(
        "mirror-twice",
        |t| {
            t.replace(
                "[\"LHipRoll\", \"RHipRoll\"]",
                "[\"LHipRoll\", \"RKneePitch\"]",
            )
        },
        |x| x,
    );
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("mirror.pairs[") && err.contains("one pair at most"),
        "{err}"
    );
    // An unknown joint.
    let (_dir, p) = variant(
        "mirror-unknown",
        |t| {
            t.replace(
                "[\"LHipRoll\", \"RHipRoll\"]",
                "[\"LHipRoll\", \"RHipRol\"]",
            )
        },
        |x| x,
    );
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("mirror.pairs[7][1]") && err.contains("RHipRol"),
        "{err}"
    );
    // A twin whose axis is not the mirror image of its joint's.
    let (_dir, p) = variant(
        "mirror-axis",
        |t| {
            t.replace(
                "[\"LHipRoll\", \"RHipRoll\"]",
                "[\"LHipRoll\", \"RHipPitch\"]",
            )
            .replace(
                "[\"LHipPitch\", \"RHipPitch\"]",
                "[\"LHipPitch\", \"RHipRoll\"]",
            )
        },
        |x| x,
    );
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("<joint name=\"RHipPitch\"> axis") && err.contains("mirror image of LHipRoll"),
        "{err}"
    );
    // Without a [mirror], the robot has none.
    let (_dir, p) = variant(
        "mirror-none",
        |t| t[..t.find("[mirror]").unwrap()].to_owned(),
        |x| x,
    );
    assert!(RobotModel::load(&p).unwrap().mirror.is_none());
}

#[test]
fn missing_joint_names_the_file_and_joint() {
    let (_dir, p) = variant(
        "missing",
        |t| t,
        |x| x.replace("name=\"LKneePitch\"", "name=\"LKnee\""),
    );
    let err = RobotModel::load(&p).unwrap_err();
    assert!(
        matches!(&err, RobotError::MissingJoint { joint, .. } if joint == "LKneePitch"),
        "{err}"
    );
    assert!(err.to_string().contains("nao.xml"));
}

#[test]
fn limit_outside_the_mjcf_range_is_refused() {
    let (_dir, p) = variant(
        "range",
        |t| t.replacen("max_deg = 65.0", "max_deg = 130.0", 1),
        |x| x,
    );
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("controlled[3].max_deg")
            && err.contains("130.000")
            && err.contains("LKneePitch"),
        "{err}"
    );
}

#[test]
fn unknown_field_is_refused_with_its_name() {
    let (_dir, p) = variant(
        "field",
        |t| t.replace("max_n = 25.0", "max_n = 25.0\nmax_newton = 3"),
        |x| x,
    );
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("max_newton") && err.contains("nao.toml"),
        "{err}"
    );
}

#[test]
fn unknown_joint_and_malformed_files_are_refused() {
    let (_dir, p) = variant(
        "joint",
        |t| t.replacen("joint = \"LHipPitch\"", "joint = \"LHip\"", 1),
        |x| x,
    );
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("controlled[2].joint") && err.contains("LHip"),
        "{err}"
    );

    let (_dir, p) = variant("toml", |t| t.replace("[fsr]", "[fsr"), |x| x);
    assert!(matches!(RobotModel::load(&p), Err(RobotError::Toml { .. })));

    let (_dir, p) = variant("xml", |t| t, |x| x.replace("</worldbody>", ""));
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("invalid MJCF") && err.contains("nao.xml"),
        "{err}"
    );

    let err = RobotModel::load("/nonexistent/robot.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("/nonexistent/robot.toml"), "{err}");
}

#[test]
fn a_coupling_chain_is_refused() {
    // LHipYawPitch leads RHipYawPitch; making it follow another joint too is a chain.
    let (_dir, p) = variant(
        "chain",
        |t| {
            t.replace(
                "[[coupling]]\njoint = \"RHipYawPitch\"",
                "[[coupling]]\njoint = \"LHipYawPitch\"\nfollows = \"LHipRoll\"\n\n[[coupling]]\njoint = \"RHipYawPitch\"",
            )
        },
        |x| x,
    );
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("coupling[1]") && err.contains("followed by none"),
        "{err}"
    );
}

#[test]
fn a_leg_joint_turning_against_its_role_is_refused_by_name() {
    // The ROBOTIS data sheet's right hip pitch turns about -y; the model must turn it
    // round (and negate its range) so that a positive angle bends both legs alike.
    let (_dir, p) = variant(
        "axis",
        |t| t,
        |x| {
            x.replace(
                "<joint name=\"RHipPitch\" axis=\"0 1 0\"",
                "<joint name=\"RHipPitch\" axis=\"0 -1 0\"",
            )
        },
    );
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("nao.xml")
            && err.contains("RHipPitch")
            && err.contains("0.0000 -1.0000 0.0000"),
        "{err}"
    );
    assert!(
        err.contains("hip_pitch") && err.contains("0.0000 1.0000 0.0000"),
        "{err}"
    );
}

#[test]
fn a_sole_of_several_boxes_and_the_pose_regions_scale_are_read() {
    let robot = RobotModel::load(nao_toml()).unwrap();
    assert_eq!(
        robot.sole_geoms,
        [vec!["LSole".to_owned()], vec!["RSole".to_owned()]]
    );
    assert_eq!(robot.pose_region_scale, [1.0, 1.0]);
    let op3 = RobotModel::load(nao_toml().with_file_name("../op3/op3.toml")).unwrap();
    assert_eq!(op3.sole_geoms[1], ["r_sole", "r_sole_wide"]);
    assert_eq!(op3.pose_region_scale, [0.886, 0.819]);
    assert!(op3.walk.is_some() && op3.joints.len() == 20);
    let (_dir, p) = variant(
        "scale",
        |t| {
            t.replace(
                "max_n = 25.0",
                "max_n = 25.0\npose_region_scale = [1.0, -2.0]",
            )
        },
        |x| x,
    );
    let err = RobotModel::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("fsr.pose_region_scale[1]") && err.contains("-2"),
        "{err}"
    );
}
