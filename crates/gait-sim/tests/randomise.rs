//! The physics settings of domain randomisation (`SimConfig`'s damping, masses,
//! armature, joint friction, contact softness, friction cone and physics step): each
//! changes the physics the way it should, leaves the world as it was at its
//! default, refuses an impossible value by name, and lets the robot stand at the
//! ends of the ranges the continuous walk draws from.

use crate::common;

use gait_sim::{FrictionCone, SimConfig, SimError, World};

/// The NAO's world with `config`.
fn world_with(config: SimConfig) -> World {
    World::new(&common::nao(), config).expect("the NAO world builds")
}

/// Everything the robot and the truth read after a knee ramp and a second of
/// standing: equal only if the two runs are the same physics.
fn run(config: SimConfig) -> String {
    let mut w = world_with(config);
    let goal = common::stand_with(&w, &[(common::joint("LKneePitch"), 15.0)]);
    w.ramp_targets(&goal, 0.2).unwrap();
    w.run_for(1.0).unwrap();
    format!(
        "{:?} {:?} {}",
        w.ground_truth(),
        w.sense(),
        w.positive_work_j()
    )
}

/// The left knee's step response on the stand: its share of a 3 degree step after
/// each of the first `steps` physics steps.
fn knee_step(config: SimConfig, steps: usize) -> Vec<f64> {
    let mut w = world_with(config);
    let knee = common::joint("LKneePitch");
    w.set_on_stand(true).unwrap();
    w.run_for(1.0).unwrap();
    let (q0, step) = (w.sense().joints[knee], 3f64.to_radians());
    w.set_target(knee, w.targets()[knee] + step).unwrap();
    (0..steps)
        .map(|_| {
            w.step().unwrap();
            (w.sense().joints[knee] - q0) / step
        })
        .collect()
}

/// The seconds the knee takes to reach 63 % of its step.
fn t63(config: SimConfig) -> f64 {
    let dt = config.timestep_s;
    let k = knee_step(config, 500).iter().position(|&m| m >= 0.63);
    (k.expect("the knee reaches 63 % of its step") + 1) as f64 * dt
}

#[test]
fn every_new_setting_at_its_default_leaves_the_world_as_it_was() {
    let explicit = SimConfig {
        servo_damping_scale: 1.0,
        link_mass_scale: 1.0,
        torso_mass_scale: 1.0,
        joint_armature_add: 0.0,
        joint_friction_loss: None,
        contact_timeconst_s: None,
        friction_cone: None,
        ..SimConfig::default()
    };
    assert_eq!(run(explicit.clone()), run(SimConfig::default()));
    // A config file of today reads as the default, and the default writes the
    // same text as before these fields existed.
    let text = toml::to_string(&explicit).unwrap();
    for field in [
        "servo_damping_scale",
        "link_mass_scale",
        "torso_mass_scale",
        "joint_armature_add",
        "joint_friction_loss",
        "contact_timeconst_s",
        "friction_cone",
    ] {
        assert!(
            !text.contains(field),
            "{field} written at its default:\n{text}"
        );
    }
    assert_eq!(toml::from_str::<SimConfig>(&text).unwrap(), explicit);
    let set = SimConfig {
        friction_cone: Some(FrictionCone::Elliptic),
        joint_friction_loss: Some(0.05),
        ..SimConfig::default()
    };
    let text = toml::to_string(&set).unwrap();
    assert!(text.contains("friction_cone = \"elliptic\""), "{text}");
    assert_eq!(toml::from_str::<SimConfig>(&text).unwrap(), set);
}

#[test]
fn heavier_links_weigh_more_on_the_force_sensors() {
    let mut nominal = world_with(SimConfig::default());
    let mut heavy = world_with(SimConfig {
        link_mass_scale: 1.2,
        ..SimConfig::default()
    });
    let (m0, m1) = (nominal.robot_mass_kg(), heavy.robot_mass_kg());
    assert!((m1 / m0 - 1.2).abs() < 1e-9, "{m0} kg -> {m1} kg");
    nominal.run_for(2.0).unwrap();
    heavy.run_for(2.0).unwrap();
    let (f0, f1) = (nominal.sense().fsr_total(), heavy.sense().fsr_total());
    assert!(
        (f1 / f0 - 1.2).abs() < 0.02,
        "FSR sum {f0:.2} N -> {f1:.2} N"
    );
}

#[test]
fn the_torso_scale_adds_to_the_torso_alone() {
    let mass = |link: f64, torso: f64| {
        world_with(SimConfig {
            link_mass_scale: link,
            torso_mass_scale: torso,
            ..SimConfig::default()
        })
        .robot_mass_kg()
    };
    let m = mass(1.0, 1.0);
    let torso = mass(1.0, 2.0) - m;
    assert!(
        torso > 0.1 * m && torso < 0.6 * m,
        "torso {torso} kg of {m} kg"
    );
    assert!((mass(1.0, 1.5) - m - 0.5 * torso).abs() < 1e-9);
    // On top of the links' scale.
    assert!((mass(1.1, 1.5) - 1.1 * (m + 0.5 * torso)).abs() < 1e-9);
}

#[test]
fn more_servo_damping_slows_the_step_response() {
    let damped = |d: f64| SimConfig {
        servo_damping_scale: d,
        ..SimConfig::default()
    };
    let knee = common::joint("LKneePitch");
    let kv = |d| world_with(damped(d)).servo_damping(knee).unwrap();
    assert!((kv(1.5) - 1.5 * kv(1.0)).abs() < 1e-12, "kv {}", kv(1.0));
    let (soft, nominal, stiff) = (t63(damped(0.5)), t63(damped(1.0)), t63(damped(2.0)));
    assert!(
        soft < nominal && nominal < stiff,
        "{soft} s, {nominal} s, {stiff} s"
    );
}

#[test]
fn more_armature_slows_the_step_response() {
    let nominal = t63(SimConfig::default());
    let heavy = t63(SimConfig {
        joint_armature_add: 0.1,
        ..SimConfig::default()
    });
    assert!(heavy > nominal, "{nominal} s -> {heavy} s");
}

#[test]
fn joint_friction_holds_a_servo_short_of_its_target() {
    let end = |f: f64| {
        let config = SimConfig {
            joint_friction_loss: Some(f),
            ..SimConfig::default()
        };
        *knee_step(config, 500).last().unwrap()
    };
    let (free, stuck) = (end(0.0), end(1.0));
    assert!(
        (free - 1.0).abs() < 0.05,
        "without friction {free:.3} of the step"
    );
    assert!(
        stuck < free - 0.05,
        "with 1 N·m {stuck:.3} of the step, {free:.3} without"
    );
}

#[test]
fn softer_contacts_let_the_robot_sink() {
    let height = |t: Option<f64>| {
        let mut w = world_with(SimConfig {
            contact_timeconst_s: t,
            ..SimConfig::default()
        });
        w.run_for(1.0).unwrap();
        w.ground_truth().torso_height_m
    };
    let (nominal, same, soft) = (height(None), height(Some(0.02)), height(Some(0.08)));
    // The file's time constant is MuJoCo's 0.02 s: writing it changes nothing.
    assert!((same - nominal).abs() < 1e-9, "{nominal} m vs {same} m");
    assert!(soft < nominal - 1e-4, "{nominal} m -> {soft} m");
}

#[test]
fn the_elliptic_cone_is_other_physics() {
    let elliptic = SimConfig {
        friction_cone: Some(FrictionCone::Elliptic),
        ..SimConfig::default()
    };
    assert_ne!(run(elliptic), run(SimConfig::default()));
    let pyramidal = SimConfig {
        friction_cone: Some(FrictionCone::Pyramidal),
        ..SimConfig::default()
    };
    assert_eq!(run(pyramidal), run(SimConfig::default()), "the file's cone");
}

#[test]
fn a_finer_physics_step_takes_more_steps_per_control_step() {
    for (dt, steps) in [(0.001, 20), (0.002, 10), (0.004, 5)] {
        let config = SimConfig {
            timestep_s: dt,
            ..SimConfig::default()
        };
        assert_eq!(config.steps_per(0.02, "control_dt_s").unwrap(), steps);
        let mut w = world_with(config);
        let before = gait_sim::thread_physics_steps();
        w.run_for(0.02).unwrap();
        assert_eq!(gait_sim::thread_physics_steps() - before, steps as u64);
    }
}

#[test]
fn the_robot_stands_five_seconds_at_every_extreme() {
    let d = SimConfig::default;
    let extremes = [
        (
            "link_mass_scale 0.7",
            SimConfig {
                link_mass_scale: 0.7,
                ..d()
            },
        ),
        (
            "link_mass_scale 1.3",
            SimConfig {
                link_mass_scale: 1.3,
                ..d()
            },
        ),
        (
            "torso_mass_scale 0.7",
            SimConfig {
                torso_mass_scale: 0.7,
                ..d()
            },
        ),
        (
            "torso_mass_scale 1.3",
            SimConfig {
                torso_mass_scale: 1.3,
                ..d()
            },
        ),
        (
            "servo_damping_scale 0.5",
            SimConfig {
                servo_damping_scale: 0.5,
                ..d()
            },
        ),
        (
            "servo_damping_scale 1.5",
            SimConfig {
                servo_damping_scale: 1.5,
                ..d()
            },
        ),
        (
            "joint_armature_add 0.05",
            SimConfig {
                joint_armature_add: 0.05,
                ..d()
            },
        ),
        (
            "joint_friction_loss 0.2",
            SimConfig {
                joint_friction_loss: Some(0.2),
                ..d()
            },
        ),
        (
            "contact_timeconst_s 0.05",
            SimConfig {
                contact_timeconst_s: Some(0.05),
                ..d()
            },
        ),
        (
            "elliptic cone",
            SimConfig {
                friction_cone: Some(FrictionCone::Elliptic),
                ..d()
            },
        ),
        (
            "timestep_s 0.001",
            SimConfig {
                timestep_s: 0.001,
                ..d()
            },
        ),
        (
            "timestep_s 0.004",
            SimConfig {
                timestep_s: 0.004,
                ..d()
            },
        ),
    ];
    for (name, config) in extremes {
        let mut w = world_with(config);
        let start = w.ground_truth();
        for _ in 0..50 {
            w.run_for(0.1).unwrap();
            let t = w.ground_truth();
            assert!(!t.fell, "{name}: fell at {:.2} s", w.time());
            assert!(t.tilt < 5f64.to_radians(), "{name}: tilt {:.2} rad", t.tilt);
        }
        let sank = start.torso_pos[2] - w.ground_truth().torso_pos[2];
        assert!(sank.abs() < 0.01, "{name}: sank {sank:.4} m");
    }
}

#[test]
fn an_impossible_setting_names_its_field_and_value() {
    let d = SimConfig::default;
    let cases = [
        (
            SimConfig {
                servo_damping_scale: 0.1,
                ..d()
            },
            "servo_damping_scale",
            "0.1",
        ),
        (
            SimConfig {
                link_mass_scale: 3.0,
                ..d()
            },
            "link_mass_scale",
            "3",
        ),
        (
            SimConfig {
                torso_mass_scale: f64::NAN,
                ..d()
            },
            "torso_mass_scale",
            "NaN",
        ),
        (
            SimConfig {
                joint_armature_add: -0.01,
                ..d()
            },
            "joint_armature_add",
            "-0.01",
        ),
        (
            SimConfig {
                joint_friction_loss: Some(2.0),
                ..d()
            },
            "joint_friction_loss",
            "2",
        ),
        (
            SimConfig {
                contact_timeconst_s: Some(0.003),
                ..d()
            },
            "contact_timeconst_s",
            "0.003",
        ),
    ];
    for (config, field, value) in cases {
        match World::new(&common::nao(), config) {
            Err(SimError::Config {
                field: f, value: v, ..
            }) => {
                assert_eq!((f, v.as_str()), (field, value));
            }
            Err(other) => panic!("{field}: {other}"),
            Ok(_) => panic!("{field} = {value} accepted"),
        }
    }
    // Two physics steps of 2 ms are the softest limit: the error says so.
    let e = (SimConfig {
        contact_timeconst_s: Some(0.003),
        ..d()
    })
    .validate();
    assert!(e.unwrap_err().to_string().contains("0.004"));
}
