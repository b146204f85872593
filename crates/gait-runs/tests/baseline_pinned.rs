//! `baseline:normal` and `baseline:fast` in the simulator, as `eval` builds them,
//! pinned: Table 4 and the paper comparison read the same whatever modes and feedback
//! the engine gains.

use std::path::Path;

use gait_robot::RobotModel;
use gait_runs::eval::{TrialConfig, evaluate};
use gait_runs::gaits::{GaitSpec, build};
use gait_sim::SimConfig;

fn nao() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

/// Distance, largest yaw and work of each trial, to the bit.
fn trials(mode: &str) -> Vec<[u64; 3]> {
    let robot = nao();
    let config = TrialConfig {
        trials: 2,
        seconds: 3.0,
        start_perturbation_deg: 2.0,
        ..TrialConfig::default()
    };
    let text = format!("baseline:{mode}");
    let spec = GaitSpec::parse(&text).unwrap();
    let mut gait = build(&spec, &text, &robot, config.seconds, 0.1).unwrap();
    let sim = SimConfig {
        wall_distance_m: 3.0,
        ..SimConfig::default()
    };
    let r = evaluate(gait.as_mut(), &robot, &sim, &config, &mut |_| {}).unwrap();
    r.rows
        .iter()
        .map(|t| [t.distance_m, t.max_yaw_deg, t.work_j].map(f64::to_bits))
        .collect()
}

#[test]
fn normal_and_fast_trials_are_pinned_to_the_bit() {
    let got = [trials("normal"), trials("fast")];
    // Recorded on x86-64 before the omnidirectional plan and the feedback were
    // added (the physics is identical for a seed on the same kind of CPU).
    let want: [Vec<[u64; 3]>; 2] = [
        vec![
            [
                4596803620019955966,
                4607318255541745986,
                4625156089628816273,
            ],
            [
                4596955917024375034,
                4609618746146226256,
                4625131773848854654,
            ],
        ],
        vec![
            [
                4599296824689290943,
                4611734271248530997,
                4627273361468476013,
            ],
            [
                4599376346497090537,
                4612384379162317578,
                4627257000648335265,
            ],
        ],
    ];
    assert_eq!(got, want);
}
