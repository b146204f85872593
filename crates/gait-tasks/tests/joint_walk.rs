//! The continuous-control walk (`NaoJointWalk-v2`) against the contract: seeded
//! determinism, refused actions, a stand with zero actions, a fall, its config's
//! errors, and an observation that holds no ground truth.

use std::path::Path;

use gait_env::{Env, EnvError, check_env};
use gait_robot::RobotModel;
use gait_sim::{FrictionCone, SimConfig, Surface, Terrain};
use gait_tasks::joint_walk::{
    Command, CommandSampling, HEADING_LEASH_RAD, JointWalkRandomisation, ObservationNoise,
};
use gait_tasks::{JointWalkConfig, JointWalkEnv, TaskError, joint_walk_v2};

fn robot() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

fn flat() -> Terrain {
    Terrain::default()
}

fn bumps() -> Terrain {
    Terrain {
        name: "bumps".into(),
        surface: Surface::Bumps {
            max_height_m: 0.01,
            start_m: 0.2,
            spacing_m: 0.05,
            seed: 0,
        },
        ..Terrain::default()
    }
}

fn env(config: JointWalkConfig) -> JointWalkEnv {
    JointWalkEnv::new(&robot(), SimConfig::default(), config).unwrap()
}

#[test]
fn the_walk_passes_check_env() {
    let mut walk =
        joint_walk_v2(&robot(), SimConfig::default(), JointWalkConfig::default()).unwrap();
    assert_eq!(walk.id().to_string(), "NaoJointWalk-v2");
    assert_eq!(walk.max_episode_steps(), 1000, "20 s at 50 Hz");
    let report = check_env(&mut walk, 7, 60).unwrap();
    assert_eq!(report.steps, 61);
    assert!(report.refused_actions > 60, "{report:?}");
}

#[test]
fn the_walk_passes_check_env_with_every_randomisation_on() {
    let config = JointWalkConfig {
        randomise: JointWalkRandomisation {
            stiffness_spread_pct: 10.0,
            friction_range: Some([0.5, 1.0]),
            start_perturbation_deg: 2.0,
            max_action_latency_steps: 2,
            link_mass_spread_pct: 10.0,
            torso_mass_spread_pct: 10.0,
            damping_spread_pct: 10.0,
            armature_add_range: Some([0.0, 0.01]),
            friction_loss_range: Some([0.0, 0.05]),
            timestep_choices_s: vec![0.001, 0.002, 0.004],
            terrains: vec![flat(), bumps()],
            contact_timeconst_range_s: Some([0.01, 0.03]),
            friction_cones: vec![FrictionCone::Pyramidal, FrictionCone::Elliptic],
            push_impulse_range_n_s: Some([0.5, 1.5]),
            push_interval_s: [0.1, 0.2],
            max_imu_latency_steps: 2,
        },
        observation_noise: ObservationNoise {
            encoder_rad: 0.002,
            imu_angle_rad: 0.01,
            gyro_rad_s: 0.05,
        },
        ..JointWalkConfig::default()
    };
    let mut walk = env(config);
    check_env(&mut walk, 3, 20).unwrap();
    // Two seeds draw two worlds.
    walk.reset(Some(1)).unwrap();
    let first = walk.world().config().clone();
    walk.reset(Some(2)).unwrap();
    assert_ne!(&first, walk.world().config());
}

#[test]
fn one_action_per_motorised_leg_joint_and_a_bounded_observation() {
    let walk = env(JointWalkConfig::default());
    let r = robot();
    // Twelve leg joints by role; RHipYawPitch follows LHipYawPitch's motor.
    assert_eq!(walk.legs().sensed().len(), 12);
    assert_eq!(walk.action_space().dim(), 11);
    let follower = r.joint("RHipYawPitch").unwrap();
    assert!(!walk.legs().actuated().contains(&follower));
    // 3 gravity + 3 gyro + 12 angles + 12 speeds + 8 FSRs + 11 actions + 2 phase + 1 command
    // + 1 heading.
    assert_eq!(walk.observation_space().dim(), 53);
}

#[test]
fn zero_actions_stand_for_five_seconds() {
    let mut walk = env(JointWalkConfig::default());
    let first = walk.reset(Some(11)).unwrap();
    let n = walk.action_space().dim();
    let h0 = walk.world().ground_truth().torso_height_m;
    for k in 0..250 {
        let step = walk.step(vec![0.0; n]).unwrap();
        assert!(!step.terminated, "fell at step {k}: {:?}", step.info);
        assert!(step.reward.term("alive").unwrap() > 0.0);
    }
    let truth = walk.world().ground_truth();
    assert!(
        (truth.torso_height_m - h0).abs() < 0.01,
        "{h0} -> {}",
        truth.torso_height_m
    );
    assert!(truth.tilt < 0.1, "tilt {}", truth.tilt);
    // The observation starts with the phase at 0, the command, and no heading.
    let d = walk.observation_space().dim();
    assert_eq!(&first[d - 4..], &[1.0, 0.0, 0.2, 0.0]);
}

#[test]
fn b_humans_walk_posture_stands_too() {
    // B-Human's learned walk adds its actions to hip pitch -0.2, knee 0.4 and ankle
    // pitch -0.25 rad: as offsets from StandInit by role, that posture stands 5 s
    // (leaning 3.6 degrees forward; StandInit, the default, stands upright).
    let r = robot();
    let leg = r.legs[0];
    let config = JointWalkConfig {
        hip_pitch_offset_rad: -0.2 - r.stand_init[leg.hip_pitch],
        knee_offset_rad: 0.4 - r.stand_init[leg.knee_pitch],
        ankle_pitch_offset_rad: -0.25 - r.stand_init[leg.ankle_pitch],
        ..JointWalkConfig::default()
    };
    let mut walk = env(config);
    walk.reset(Some(1)).unwrap();
    let n = walk.action_space().dim();
    for k in 0..250 {
        assert!(
            !walk.step(vec![0.0; n]).unwrap().terminated,
            "fell at step {k}"
        );
    }
    assert!(walk.world().ground_truth().tilt < 0.1);
}

#[test]
fn a_wild_action_sequence_falls_and_pays_the_fall_term() {
    let mut walk = env(JointWalkConfig::default());
    walk.reset(Some(5)).unwrap();
    let n = walk.action_space().dim();
    for k in 0..1000 {
        // All joints to one end of the box and back every 0.2 s.
        let a = if (k / 10) % 2 == 0 { 1.0 } else { -1.0 };
        let step = walk.step(vec![a; n]).unwrap();
        if step.terminated {
            assert!(!step.truncated);
            assert_eq!(step.reward.term("fall"), Some(-walk.config().rewards.fall));
            assert!(matches!(
                walk.step(vec![0.0; n]),
                Err(EnvError::NeedsReset { .. })
            ));
            return;
        }
        assert_eq!(step.reward.term("fall"), Some(0.0));
    }
    panic!("20 s of wild actions and no fall");
}

#[test]
fn invalid_actions_are_refused_and_change_nothing() {
    let mut walk = env(JointWalkConfig::default());
    let mut twin = env(JointWalkConfig::default());
    walk.reset(Some(9)).unwrap();
    twin.reset(Some(9)).unwrap();
    let n = walk.action_space().dim();
    let before = (walk.world().time(), walk.world().ground_truth());
    let mut nan = vec![0.0; n];
    nan[3] = f32::NAN;
    let mut outside = vec![0.0; n];
    outside[0] = 1.5;
    assert!(matches!(
        walk.step(nan),
        Err(EnvError::ActionNotFinite { index: 3, .. })
    ));
    assert!(matches!(
        walk.step(outside),
        Err(EnvError::ActionOutsideBox { index: 0, .. })
    ));
    assert!(matches!(
        walk.step(vec![0.0; n + 1]),
        Err(EnvError::ActionShape { .. })
    ));
    assert_eq!((walk.world().time(), walk.world().ground_truth()), before);
    let action = vec![0.3; n];
    assert_eq!(
        walk.step(action.clone()).unwrap(),
        twin.step(action).unwrap()
    );
}

#[test]
fn a_config_error_names_the_field_and_the_value() {
    let typo = toml::from_str::<JointWalkConfig>("action_scale = 0.3").unwrap_err();
    assert!(typo.to_string().contains("action_scale"), "{typo}");
    let config: JointWalkConfig = toml::from_str("[rewards]\nvelocity = 2.0").unwrap();
    assert_eq!(config.rewards.velocity, 2.0);

    let sim = SimConfig::default();
    let bad = |config: JointWalkConfig| config.validate(&sim).unwrap_err().to_string();
    let off_step = bad(JointWalkConfig {
        control_dt_s: 0.021,
        ..JointWalkConfig::default()
    });
    assert!(
        off_step.contains("joint_walk.control_dt_s") && off_step.contains("0.021"),
        "{off_step}"
    );
    assert!(
        off_step.contains("0.002"),
        "names the physics step: {off_step}"
    );
    let mut config = JointWalkConfig::default();
    config.randomise.stiffness_spread_pct = 80.0;
    match config.validate(&sim) {
        Err(TaskError::InvalidField { field, value, .. }) => {
            assert_eq!(field, "joint_walk.randomise.stiffness_spread_pct");
            assert_eq!(value, "80");
        }
        other => panic!("{other:?}"),
    }
    assert!(JointWalkEnv::new(&robot(), sim, config).is_err());
}

#[test]
fn the_observation_holds_no_ground_truth() {
    // The wall is in the ground truth (and the sonars see it), not in the walk's
    // observation: moving it moves nothing the policy reads.
    let near = JointWalkConfig {
        wall_distance_m: 0.5,
        ..JointWalkConfig::default()
    };
    let far = JointWalkConfig {
        wall_distance_m: 3.0,
        ..JointWalkConfig::default()
    };
    let mut a = JointWalkEnv::new(&robot(), SimConfig::default(), near).unwrap();
    let mut b = JointWalkEnv::new(&robot(), SimConfig::default(), far).unwrap();
    assert_eq!(a.reset(Some(4)).unwrap(), b.reset(Some(4)).unwrap());
    let n = a.action_space().dim();
    for k in 0..25 {
        let action: Vec<f32> = (0..n).map(|i| (0.1 * (k + i) as f32).sin() * 0.2).collect();
        let (sa, sb) = (a.step(action.clone()).unwrap(), b.step(action).unwrap());
        assert_eq!(sa.observation, sb.observation, "step {k}");
        assert_eq!(sa.terminated, sb.terminated, "step {k}");
        if sa.terminated {
            break;
        }
    }
    let (ta, tb) = (a.world().ground_truth(), b.world().ground_truth());
    assert!((tb.wall_distance_m - ta.wall_distance_m - 2.5).abs() < 1e-9);
}

/// Issue: the world's default wall stands 0.5 m ahead, and every policy learned to
/// walk into it and stop 0.42 m along. The walk's own wall is 30 m away.
#[test]
fn the_walk_meets_no_wall_within_its_course() {
    let mut env =
        JointWalkEnv::new(&robot(), SimConfig::default(), JointWalkConfig::default()).unwrap();
    env.reset(Some(1)).unwrap();
    assert!(env.world().ground_truth().wall_distance_m > 29.0);
}

/// Every randomisation of the physics on, each over a range of its own.
fn physics_randomised() -> JointWalkRandomisation {
    JointWalkRandomisation {
        stiffness_spread_pct: 10.0,
        link_mass_spread_pct: 10.0,
        torso_mass_spread_pct: 20.0,
        damping_spread_pct: 10.0,
        armature_add_range: Some([0.0, 0.01]),
        friction_loss_range: Some([0.0, 0.05]),
        timestep_choices_s: vec![0.001, 0.002, 0.004],
        ..JointWalkRandomisation::default()
    }
}

#[test]
fn each_episode_draws_its_physics_and_says_which() {
    let config = JointWalkConfig {
        randomise: physics_randomised(),
        ..JointWalkConfig::default()
    };
    let mut walk = env(config);
    let n = walk.action_space().dim();
    let mut steps_seen = std::collections::BTreeSet::new();
    for seed in 0..6 {
        walk.reset(Some(seed)).unwrap();
        let info = walk.step(vec![0.0; n]).unwrap().info;
        let (d, sim) = (info.draws, walk.world().config().clone());
        assert!((0.9..=1.1).contains(&d.stiffness_scale), "{d:?}");
        assert!((0.9..=1.1).contains(&d.link_mass_scale), "{d:?}");
        assert!((0.8..=1.2).contains(&d.torso_mass_scale), "{d:?}");
        assert!((0.9..=1.1).contains(&d.damping_scale), "{d:?}");
        assert!((0.0..=0.01).contains(&d.armature_add), "{d:?}");
        assert!((0.0..=0.05).contains(&d.friction_loss.unwrap()), "{d:?}");
        // What is recorded is what the world was built with.
        assert_eq!(
            (d.link_mass_scale, d.torso_mass_scale, d.damping_scale),
            (
                sim.link_mass_scale,
                sim.torso_mass_scale,
                sim.servo_damping_scale
            )
        );
        assert_eq!(
            (d.armature_add, d.friction_loss),
            (sim.joint_armature_add, sim.joint_friction_loss)
        );
        assert_eq!(d.timestep_s, sim.timestep_s);
        // A control step is 20 ms whatever the physics step.
        assert_eq!(
            d.physics_steps_per_control as f64 * d.timestep_s,
            0.02,
            "{d:?}"
        );
        assert!((info.sim_time_s - walk.world().time()).abs() < 1e-12);
        steps_seen.insert(d.physics_steps_per_control);
        // The draws of one seed are the same draws.
        walk.reset(Some(seed)).unwrap();
        assert_eq!(walk.step(vec![0.0; n]).unwrap().info.draws, d);
    }
    assert!(
        steps_seen.len() >= 2,
        "six seeds drew one physics step: {steps_seen:?}"
    );
}

#[test]
fn a_randomised_step_that_does_not_divide_the_control_step_is_refused() {
    let sim = SimConfig::default();
    let refused = |r: JointWalkRandomisation| {
        let config = JointWalkConfig {
            randomise: r,
            ..JointWalkConfig::default()
        };
        match config.validate(&sim) {
            Err(TaskError::InvalidField { field, value, .. }) => (field, value),
            other => panic!("{other:?}"),
        }
    };
    let (field, value) = refused(JointWalkRandomisation {
        timestep_choices_s: vec![0.002, 0.003],
        ..JointWalkRandomisation::default()
    });
    assert_eq!(
        (field.as_str(), value.as_str()),
        ("joint_walk.randomise.timestep_choices_s", "0.003")
    );
    let (field, value) = refused(JointWalkRandomisation {
        link_mass_spread_pct: 40.0,
        ..JointWalkRandomisation::default()
    });
    assert_eq!(
        (field.as_str(), value.as_str()),
        ("joint_walk.randomise.link_mass_spread_pct", "40")
    );
    let (field, value) = refused(JointWalkRandomisation {
        armature_add_range: Some([0.05, 0.01]),
        ..JointWalkRandomisation::default()
    });
    assert_eq!(
        (field.as_str(), value.as_str()),
        ("joint_walk.randomise.armature_add_range", "0.01")
    );
    let (field, value) = refused(JointWalkRandomisation {
        friction_loss_range: Some([0.0, 2.0]),
        ..JointWalkRandomisation::default()
    });
    assert_eq!(
        (field.as_str(), value.as_str()),
        ("joint_walk.randomise.friction_loss_range", "2")
    );
    // A default config writes none of the new fields.
    let text = toml::to_string(&JointWalkConfig::default()).unwrap();
    for field in [
        "link_mass_spread_pct",
        "armature_add_range",
        "timestep_choices_s",
    ] {
        assert!(!text.contains(field), "{field}:\n{text}");
    }
}

#[test]
fn zero_actions_stand_five_seconds_at_every_randomisation_extreme() {
    // The ends of each validated range: the spreads through the world's own
    // settings (a draw within ± p lands inside them), the ranges and the physics
    // step through the randomisation itself.
    let (r, s) = (JointWalkRandomisation::default, SimConfig::default);
    let cases = [
        (
            "link mass -30 %",
            SimConfig {
                link_mass_scale: 0.7,
                ..s()
            },
            r(),
        ),
        (
            "link mass +30 %",
            SimConfig {
                link_mass_scale: 1.3,
                ..s()
            },
            r(),
        ),
        (
            "torso mass -30 %",
            SimConfig {
                torso_mass_scale: 0.7,
                ..s()
            },
            r(),
        ),
        (
            "torso mass +30 %",
            SimConfig {
                torso_mass_scale: 1.3,
                ..s()
            },
            r(),
        ),
        (
            "damping -50 %",
            SimConfig {
                servo_damping_scale: 0.5,
                ..s()
            },
            r(),
        ),
        (
            "damping +50 %",
            SimConfig {
                servo_damping_scale: 1.5,
                ..s()
            },
            r(),
        ),
        (
            "armature +0.1",
            s(),
            JointWalkRandomisation {
                armature_add_range: Some([0.1, 0.1]),
                ..r()
            },
        ),
        (
            "friction 1 N·m",
            s(),
            JointWalkRandomisation {
                friction_loss_range: Some([1.0, 1.0]),
                ..r()
            },
        ),
        (
            "step 1 ms",
            s(),
            JointWalkRandomisation {
                timestep_choices_s: vec![0.001],
                ..r()
            },
        ),
        (
            "step 4 ms",
            s(),
            JointWalkRandomisation {
                timestep_choices_s: vec![0.004],
                ..r()
            },
        ),
        (
            "step 10 ms",
            s(),
            JointWalkRandomisation {
                timestep_choices_s: vec![0.01],
                ..r()
            },
        ),
    ];
    for (name, sim, randomise) in cases {
        let config = JointWalkConfig {
            randomise,
            ..JointWalkConfig::default()
        };
        let mut walk = JointWalkEnv::new(&robot(), sim, config).unwrap();
        walk.reset(Some(3)).unwrap();
        let n = walk.action_space().dim();
        let h0 = walk.world().ground_truth().torso_height_m;
        for k in 0..250 {
            let step = walk.step(vec![0.0; n]).unwrap();
            assert!(!step.terminated, "{name}: fell at step {k}");
        }
        let truth = walk.world().ground_truth();
        assert!(
            (truth.torso_height_m - h0).abs() < 0.01,
            "{name}: {h0} -> {}",
            truth.torso_height_m
        );
        assert!(truth.tilt < 0.1, "{name}: tilt {}", truth.tilt);
    }
}

/// The heading is observed from the inertial unit, 0 at the start, and a turn
/// away from it costs the `heading` term.
#[test]
fn the_heading_since_the_start_is_observed_and_a_turn_away_is_paid_for() {
    let mut walk = env(JointWalkConfig::default());
    let first = walk.reset(Some(3)).unwrap();
    assert_eq!(*first.last().unwrap(), 0.0, "the heading starts at 0");
    let n = walk.action_space().dim();
    let s = walk.step(vec![0.0; n]).unwrap();
    assert_eq!(
        s.reward.term("heading"),
        Some(-(s.info.motion.heading_error_rad.powi(2) as f32))
    );
}

#[test]
fn episodes_draw_their_terrain_and_contact_softness_and_the_friction_range_overrides() {
    let config = JointWalkConfig {
        randomise: JointWalkRandomisation {
            terrains: vec![flat(), bumps()],
            friction_range: Some([0.4, 0.6]),
            contact_timeconst_range_s: Some([0.01, 0.03]),
            friction_cones: vec![FrictionCone::Pyramidal, FrictionCone::Elliptic],
            ..JointWalkRandomisation::default()
        },
        ..JointWalkConfig::default()
    };
    let mut walk = env(config);
    let (mut names, mut bump_seeds, mut cones) = (Vec::new(), Vec::new(), Vec::new());
    for seed in 0..8 {
        walk.reset(Some(seed)).unwrap();
        let sim = walk.world().config();
        let friction = sim.terrain.friction.unwrap();
        assert!((0.4..=0.6).contains(&friction), "{friction}");
        let softness = sim.contact_timeconst_s.unwrap();
        assert!((0.01..=0.03).contains(&softness), "{softness}");
        names.push(sim.terrain.name.clone());
        cones.push(sim.friction_cone.unwrap());
        if let Surface::Bumps { seed, .. } = sim.terrain.surface {
            bump_seeds.push(seed);
        }
    }
    assert!(
        names.iter().any(|n| n == "flat") && names.iter().any(|n| n == "bumps"),
        "{names:?}"
    );
    assert!(cones.contains(&FrictionCone::Elliptic) && cones.contains(&FrictionCone::Pyramidal));
    bump_seeds.dedup();
    assert!(
        bump_seeds.len() >= 2,
        "each episode draws its bumps: {bump_seeds:?}"
    );
    // One seed, one world.
    walk.reset(Some(3)).unwrap();
    let again = walk.world().config().clone();
    walk.reset(Some(3)).unwrap();
    assert_eq!(&again, walk.world().config());
}

/// The torso's horizontal speed after `steps` zero-action steps of an episode of
/// `seed`, by ground truth.
fn torso_speed_after(walk: &mut JointWalkEnv, seed: u64, steps: usize) -> f64 {
    let n = walk.action_space().dim();
    walk.reset(Some(seed)).unwrap();
    let mut before = walk.world().ground_truth().torso_pos;
    let mut speed = 0.0;
    for _ in 0..steps {
        walk.step(vec![0.0; n]).unwrap();
        let now = walk.world().ground_truth().torso_pos;
        speed = (now[0] - before[0]).hypot(now[1] - before[1]) / 0.02;
        before = now;
    }
    speed
}

#[test]
fn pushes_come_at_their_drawn_times_and_move_the_torso() {
    let pushed = |range: Option<[f64; 2]>| JointWalkConfig {
        randomise: JointWalkRandomisation {
            push_impulse_range_n_s: range,
            push_interval_s: [0.5, 0.5],
            ..JointWalkRandomisation::default()
        },
        ..JointWalkConfig::default()
    };
    let (mut calm, mut pushed_env) = (env(pushed(None)), env(pushed(Some([2.0, 2.0]))));
    // Before the first push (at 0.5 s) the two stand alike, bit for bit.
    assert_eq!(
        torso_speed_after(&mut calm, 4, 20),
        torso_speed_after(&mut pushed_env, 4, 20)
    );
    // Just after it, 2 N·s on a 5.3 kg robot moves its torso at a few cm/s.
    let (still, moved) = (
        torso_speed_after(&mut calm, 4, 30),
        torso_speed_after(&mut pushed_env, 4, 30),
    );
    assert!(still < 0.02, "standing: {still} m/s");
    assert!(moved > 0.05, "pushed: {moved} m/s");
    // The pushes of a seed are the same pushes.
    assert_eq!(moved, torso_speed_after(&mut pushed_env, 4, 30));
}

#[test]
fn a_late_inertial_unit_shows_the_readings_of_steps_before() {
    let late = JointWalkConfig {
        randomise: JointWalkRandomisation {
            max_imu_latency_steps: 2,
            ..JointWalkRandomisation::default()
        },
        ..JointWalkConfig::default()
    };
    let (mut on_time, mut late) = (env(JointWalkConfig::default()), env(late));
    let n = on_time.action_space().dim();
    // A seed that draws a latency of 2 steps.
    let seed = (0..64)
        .find(|&s| {
            late.reset(Some(s)).unwrap();
            late.step(vec![0.0; n])
                .unwrap()
                .info
                .draws
                .imu_latency_steps
                == 2
        })
        .expect("a seed of 64 draws the largest latency");
    let wave = |k: usize| {
        (0..n)
            .map(|j| 0.6 * ((k + j) as f32 * 0.7).sin())
            .collect::<Vec<f32>>()
    };
    let imu = |x: &[f32]| x[..6].to_vec();
    let mut seen = vec![imu(&on_time.reset(Some(seed)).unwrap())];
    let first_late = late.reset(Some(seed)).unwrap();
    assert_eq!(imu(&first_late), seen[0], "at the start the first reading");
    for k in 0..10 {
        let now = on_time.step(wave(k)).unwrap().observation;
        seen.push(imu(&now));
        let x = late.step(wave(k)).unwrap().observation;
        let expected = &seen[seen.len().saturating_sub(3)];
        assert_eq!(&imu(&x), expected, "step {k}: two steps late");
        // The physics is the same, and the rest of the observation on time.
        assert_eq!(x[6..], now[6..], "step {k}");
    }
}

fn command_walker(held: Option<Command>, hold_s: [f64; 2]) -> JointWalkEnv {
    env(JointWalkConfig {
        commands: Some(CommandSampling {
            hold_s,
            ..CommandSampling::default()
        }),
        held_command: held,
        ..JointWalkConfig::default()
    })
}

#[test]
fn the_command_walker_passes_check_env_and_observes_three_parts_of_command() {
    let mut walk = command_walker(None, [0.5, 1.0]);
    assert_eq!(walk.id().to_string(), "NaoCommandWalk-v1");
    let straight = env(JointWalkConfig::default());
    assert_eq!(
        walk.observation_space().dim(),
        straight.observation_space().dim() + 2
    );
    check_env(&mut walk, 5, 60).unwrap();
}

#[test]
fn commands_are_redrawn_within_an_episode_from_its_seed() {
    let mut walk = command_walker(None, [0.5, 0.5]);
    let n = walk.action_space().dim();
    let commands = |walk: &mut JointWalkEnv, seed| {
        walk.reset(Some(seed)).unwrap();
        (0..80)
            .map(|_| walk.step(vec![0.0; n]).unwrap().info.command.unwrap())
            .collect::<Vec<Command>>()
    };
    let first = commands(&mut walk, 11);
    // A command holds 0.5 s (25 control steps), then the next is drawn.
    assert!(
        first[..25].iter().all(|c| *c == first[0]),
        "{:?}",
        &first[..26]
    );
    let changes = first.windows(2).filter(|w| w[0] != w[1]).count();
    assert!((1..=3).contains(&changes), "{changes} changes in 1.6 s");
    assert_eq!(first, commands(&mut walk, 11), "one seed, one sequence");
    assert_ne!(first, commands(&mut walk, 12));
    // The observation shows the command in force.
    let x = walk.reset(Some(11)).unwrap();
    let k = x.len() - 4;
    assert_eq!(x[k..k + 3], first[0].parts().map(|v| v as f32));
}

#[test]
fn a_held_yaw_rate_turns_the_observed_heading_target_and_the_heading_term() {
    let turn = Command {
        yaw_rate_rad_s: 0.5,
        ..Command::default()
    };
    let mut walk = command_walker(Some(turn), [4.0, 10.0]);
    let n = walk.action_space().dim();
    walk.reset(Some(3)).unwrap();
    let mut last = (0.0, 0.0);
    for _ in 0..50 {
        let step = walk.step(vec![0.0; n]).unwrap();
        assert_eq!(step.info.command, Some(turn), "held");
        let heading = *step.observation.last().unwrap();
        last = (heading, step.reward.term("heading").unwrap());
    }
    // Standing 1 s under 0.5 rad/s: about 0.5 rad behind the commanded heading.
    assert!((last.0 + 0.5).abs() < 0.05, "observed {}", last.0);
    assert!(last.1 < -0.2, "the heading term pays for it: {}", last.1);
    // Standing on for 5 s more: the commanded heading is held on its leash, 0.5
    // rad ahead of the heading sensed, and the heading term costs no more.
    let w = JointWalkConfig::default().rewards.heading;
    for _ in 0..250 {
        let step = walk.step(vec![0.0; n]).unwrap();
        last = (
            *step.observation.last().unwrap(),
            step.reward.term("heading").unwrap(),
        );
        let leash = HEADING_LEASH_RAD as f32;
        assert!(last.0 >= -leash - 1e-4, "observed {}", last.0);
        let most = w * (leash + 0.05).powi(2);
        assert!(last.1 >= -most, "the heading term {} past {most}", last.1);
    }
    assert!(
        (last.0 + HEADING_LEASH_RAD as f32).abs() < 0.01,
        "{}",
        last.0
    );
    // A held command needs the command walker.
    let bad = JointWalkConfig {
        held_command: Some(turn),
        ..JointWalkConfig::default()
    };
    let e = JointWalkEnv::new(&robot(), SimConfig::default(), bad)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("joint_walk.held_command"), "{e}");
}

/// The observation's mirror image against the physics: a walk stepped by the mirror
/// image of another walk's actions sees the mirror image of its observations (the
/// phase clock aside: both clocks run alike, where the image's is half a cycle on),
/// up to the model's own small asymmetries; unmirrored, the two differ widely.
#[test]
fn the_mirror_image_of_an_action_sequence_is_seen_as_the_mirror_image() {
    use gait_tasks::joint_walk::LegLayout;
    use gait_tasks::joint_walk::observation::mirror_image;
    let robot = robot();
    let commanded = |command| JointWalkConfig {
        commands: Some(CommandSampling::default()),
        held_command: Some(command),
        ..JointWalkConfig::default()
    };
    let (left, right) = (
        Command {
            vx_m_s: 0.1,
            vy_m_s: 0.05,
            yaw_rate_rad_s: 0.4,
        },
        Command {
            vx_m_s: 0.1,
            vy_m_s: -0.05,
            yaw_rate_rad_s: -0.4,
        },
    );
    for (config, image_config) in [
        (JointWalkConfig::default(), JointWalkConfig::default()),
        (commanded(left), commanded(right)),
    ] {
        let legs = LegLayout::new(&robot, &config);
        let c = config.command_dims();
        let image = mirror_image(&robot, &legs, c).unwrap().unwrap();
        let (mut a, mut b) = (env(config), env(image_config));
        let (mut oa, mut ob) = (a.reset(Some(3)).unwrap(), b.reset(Some(3)).unwrap());
        let (n, d) = (a.action_space().dim(), oa.len());
        assert_eq!((image.observation.len(), image.action.len()), (d, n));
        let mirrored = |map: &[(usize, f32)], x: &[f32]| -> Vec<f32> {
            map.iter().map(|&(from, sign)| sign * x[from]).collect()
        };
        let clock = d - c - 3..d - c - 1;
        let (mut off_image, mut off_plain) = (0.0f32, 0.0f32);
        for t in 0..40 {
            // The command walker's image has the command mirrored as well.
            if c == 3 {
                assert_eq!(
                    mirrored(&image.observation, &oa)[d - 4..d - 1],
                    ob[d - 4..d - 1]
                );
            }
            let action: Vec<f32> = (0..n)
                .map(|j| 0.3 * ((0.4 * t as f32) + j as f32).sin())
                .collect();
            let image_action = mirrored(&image.action, &action);
            oa = a.step(action).unwrap().observation;
            ob = b.step(image_action).unwrap().observation;
            let expected = mirrored(&image.observation, &oa);
            for k in (0..d).filter(|k| !clock.contains(k)) {
                off_image += (ob[k] - expected[k]).powi(2);
                off_plain += (ob[k] - oa[k]).powi(2);
            }
        }
        // Root mean squares over the steps and components: the model's own
        // asymmetries (its FSRs' places, its links) leave a few hundredths, the
        // contacts' timing most of it.
        let samples = (40 * (d - 2)) as f32;
        let (off_image, off_plain) = ((off_image / samples).sqrt(), (off_plain / samples).sqrt());
        println!("commands {c}: off its image {off_image}, off the walk unmirrored {off_plain}");
        assert!(off_image < 0.01, "off its mirror image by {off_image}");
        assert!(
            off_plain > 10.0 * off_image,
            "{off_plain} against {off_image}"
        );
    }
}

#[test]
fn a_robot_without_a_mirror_has_no_mirror_image() {
    use gait_tasks::joint_walk::LegLayout;
    use gait_tasks::joint_walk::observation::mirror_image;
    let mut robot = robot();
    robot.mirror = None;
    let config = JointWalkConfig::default();
    let legs = LegLayout::new(&robot, &config);
    assert_eq!(mirror_image(&robot, &legs, 1), Ok(None));
}

/// The command walker's teacher is read at the command in force: a grid whose
/// cycle at 0.2 m/s bends the knees 0.3 rad more than its cycle at rest pays a
/// walker holding the default posture less the faster it is told to walk, and
/// most under a still command (the posture of the cycle at rest); the grid is
/// refused without commands.
#[test]
fn the_command_grid_teaches_the_cycle_of_the_command_in_force() {
    use gait_tasks::joint_walk::{LegLayout, ReferenceCycle, ReferenceGrid};
    let robot = robot();
    let legs = LegLayout::new(&robot, &JointWalkConfig::default());
    let joints: Vec<_> = legs.actuated().to_vec();
    let names: Vec<String> = (joints.iter())
        .map(|&j| robot.joint_name(j).to_owned())
        .collect();
    let cycle = |knee_rad: f64| {
        let frame: Vec<f64> = (joints.iter().zip(&names))
            .map(|(&j, n)| {
                legs.default_posture()[j] + if n.contains("Knee") { knee_rad } else { 0.0 }
            })
            .collect();
        ReferenceCycle {
            source: format!("knees {knee_rad}"),
            period_s: 0.8,
            joints: names.clone(),
            frames: vec![frame.clone(), frame],
        }
    };
    let grid = ReferenceGrid {
        forward_m_s: vec![0.0, 0.2],
        left_m_s: vec![0.0],
        turn_rad_s: vec![0.0],
        cycles: vec![cycle(0.0), cycle(0.3)],
    };
    let imitation = |vx_m_s: f64, feedforward: bool| {
        let mut walk = env(JointWalkConfig {
            feedforward,
            commands: Some(CommandSampling::default()),
            held_command: Some(Command {
                vx_m_s,
                vy_m_s: 0.0,
                yaw_rate_rad_s: 0.0,
            }),
            command_reference: Some(grid.clone()),
            ..JointWalkConfig::default()
        });
        walk.reset(Some(0)).unwrap();
        let n = walk.action_space().dim();
        let mut last = 0.0;
        for _ in 0..10 {
            last = walk
                .step(vec![0.0; n])
                .unwrap()
                .reward
                .term("imitation")
                .unwrap();
        }
        last
    };
    let (still, slow, fast) = (
        imitation(0.0, false),
        imitation(0.05, false),
        imitation(0.2, false),
    );
    assert!(
        still > 0.9 && still > slow && slow > fast,
        "{still} {slow} {fast}"
    );
    // At 0.2 m/s the knees are 0.3 rad from the reference, sigma 0.15: exp(-4/3)
    // over the knees' share of the joints.
    assert!(fast < 0.8, "{fast}");
    // With the feed-forward the zero action walks the teacher's targets: the knees
    // bend as the cycle of the command does, and imitation pays nearly all of it.
    let (fed_slow, fed_fast) = (imitation(0.05, true), imitation(0.2, true));
    assert!(fed_slow > 0.9 && fed_fast > 0.9, "{fed_slow} {fed_fast}");
    let e = JointWalkEnv::new(
        &robot,
        SimConfig::default(),
        JointWalkConfig {
            command_reference: Some(grid),
            ..JointWalkConfig::default()
        },
    )
    .err()
    .expect("a command grid without commands")
    .to_string();
    assert!(e.contains("joint_walk.command_reference"), "{e}");
    let e = JointWalkEnv::new(
        &robot,
        SimConfig::default(),
        JointWalkConfig {
            feedforward: true,
            ..JointWalkConfig::default()
        },
    )
    .err()
    .expect("a feed-forward without a teacher")
    .to_string();
    assert!(e.contains("joint_walk.task.feedforward"), "{e}");
}
