//! Shared helpers of the gait-sim tests.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use gait_robot::{JointId, Joints, RobotModel};
use gait_sim::{SimConfig, World};

pub fn nao_toml() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml")
}

pub fn nao() -> RobotModel {
    RobotModel::load(nao_toml()).expect("robots/nao/nao.toml loads")
}

pub fn world() -> World {
    World::new(&nao(), SimConfig::default()).expect("the NAO world builds")
}

/// Moves the servo targets from the current ones to `goal` linearly over `seconds`.
pub fn ramp_to(w: &mut World, goal: &Joints<f64>, seconds: f64) {
    w.ramp_targets(goal, seconds).unwrap();
}

/// StandInit with some joints offset by the given degrees.
pub fn stand_with(w: &World, offsets_deg: &[(JointId, f64)]) -> Joints<f64> {
    let mut t = w.robot().stand_init;
    for &(j, d) in offsets_deg {
        t[j] += d.to_radians();
    }
    t
}

/// The shipped NAO's joint named `name`.
pub fn joint(name: &str) -> JointId {
    static NAO: std::sync::OnceLock<RobotModel> = std::sync::OnceLock::new();
    NAO.get_or_init(nao)
        .joint(name)
        .unwrap_or_else(|| panic!("the NAO has no joint {name}"))
}
