//! The physics settings domain randomisation varies that are written into the
//! compiled model: the robot's masses and inertias, its joints' armature and dry
//! friction, the contacts' softness and the friction cone ([`SimConfig`]'s fields
//! after `servo_stiffness_scale`; the servos' gains are set in the model spec, by
//! [`crate::World::new`]).
//!
//! Each is applied to the model's arrays after compiling, then MuJoCo's
//! `mj_setConst` recomputes what depends on them (subtree masses, the inverse
//! weights that scale the constraints). At their defaults nothing here runs: the
//! model is the file's, bit for bit.

use gait_robot::RobotModel;
use mujoco_rs::mujoco_c::mjtCone;
use mujoco_rs::prelude::*;

use crate::config::FrictionCone;
use crate::{SimConfig, SimError};

/// Whether `config` asks for any edit of the compiled model.
fn edits_model(config: &SimConfig) -> bool {
    config.link_mass_scale != 1.0
        || config.torso_mass_scale != 1.0
        || config.joint_armature_add != 0.0
        || config.joint_friction_loss.is_some()
        || config.contact_timeconst_s.is_some()
        || config.friction_cone.is_some()
}

/// Writes `config`'s masses, armature, joint friction, contact softness and cone
/// into `model`, compiled from `robot`'s file; `torso_body` is the robot's root.
pub(crate) fn apply(
    model: &mut MjModel,
    config: &SimConfig,
    robot: &RobotModel,
    torso_body: usize,
) -> Result<(), SimError> {
    if !edits_model(config) {
        return Ok(());
    }
    scale_masses(model, config, torso_body);
    let dofs = joint_dofs(model, robot)?;
    for &dof in &dofs {
        model.dof_armature_mut()[dof] += config.joint_armature_add;
        if let Some(f) = config.joint_friction_loss {
            model.dof_frictionloss_mut()[dof] = f;
        }
    }
    if let Some(t) = config.contact_timeconst_s {
        // A contact mixes its two geoms' solref; with every geom's alike, it is it.
        for solref in model.geom_solref_mut() {
            solref[0] = t;
        }
    }
    if let Some(cone) = config.friction_cone {
        model.opt_mut().cone = match cone {
            FrictionCone::Pyramidal => mjtCone::mjCONE_PYRAMIDAL,
            FrictionCone::Elliptic => mjtCone::mjCONE_ELLIPTIC,
        } as i32;
    }
    // Subtree masses, inverse weights and actuator accelerations follow the masses
    // and armature (MuJoCo's "mjModel changes": these need mj_setConst).
    MjData::new(&mut *model).set_const();
    Ok(())
}

/// Every body of the robot (the tree under the torso) times `link_mass_scale`, the
/// torso times `torso_mass_scale` on top: mass and rotational inertia alike, so
/// that each body keeps its shape of inertia (a uniform change of density).
fn scale_masses(model: &mut MjModel, config: &SimConfig, torso_body: usize) {
    let roots = model.body_rootid().to_vec();
    for (body, &root) in roots.iter().enumerate() {
        if root as usize != torso_body {
            continue; // the world and the wall
        }
        let mut k = config.link_mass_scale;
        if body == torso_body {
            k *= config.torso_mass_scale;
        }
        model.body_mass_mut()[body] *= k;
        for i in model.body_inertia_mut()[body].iter_mut() {
            *i *= k;
        }
    }
}

/// The degree of freedom of every joint of `robot`'s joint table.
fn joint_dofs(model: &MjModel, robot: &RobotModel) -> Result<Vec<usize>, SimError> {
    let joints = &robot.joints;
    joints
        .ids()
        .map(|j| {
            let name = joints.name(j);
            let id = model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, name)
                .ok_or_else(|| SimError::Missing {
                    path: robot.mjcf_path.clone(),
                    kind: "joint",
                    name: name.to_owned(),
                })?;
            Ok(model.jnt_dofadr()[id] as usize)
        })
        .collect()
}
