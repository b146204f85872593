//! Terrains: every file of `terrains/` builds, the robot stands on it, the engine's
//! ground is where the description says, the fall rule measures from the ground, and
//! a push delivers its impulse.

use crate::common;

use std::path::Path;

use common::nao;
use gait_sim::{Push, SimConfig, Surface, Terrain, World};

fn terrains() -> Vec<Terrain> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../terrains");
    let mut all: Vec<Terrain> = std::fs::read_dir(&dir)
        .expect("terrains/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            let t: Terrain =
                toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert_eq!(
                Some(t.name.as_str()),
                p.file_stem().and_then(|s| s.to_str()),
                "a terrain file is named after its terrain"
            );
            t
        })
        .collect();
    all.sort_by(|a, b| a.name.cmp(&b.name));
    assert!(all.len() >= 13, "{} terrains", all.len());
    all
}

fn on(terrain: &Terrain) -> World {
    let sim = SimConfig {
        terrain: terrain.clone(),
        wall_distance_m: 3.0,
        ..SimConfig::default()
    };
    World::new(&nao(), sim).unwrap_or_else(|e| panic!("{}: {e}", terrain.name))
}

#[test]
fn the_robot_stands_on_every_terrain_as_on_the_flat_floor() {
    let flat = World::new(&nao(), SimConfig::default()).unwrap();
    let height = flat.ground_truth().torso_height_m;
    for t in terrains() {
        t.validate().unwrap();
        let mut w = on(&t);
        w.run_for(2.0).unwrap();
        let truth = w.ground_truth();
        assert!(!truth.fell, "{}", t.name);
        assert!(
            (truth.torso_height_m - height).abs() < 0.002,
            "{}: torso {:.4} m above the ground, {:.4} m on the flat floor",
            t.name,
            truth.torso_height_m,
            height
        );
    }
}

#[test]
fn the_engine_ground_is_where_the_description_puts_it() {
    // The shipped terrains, and bumps whose lattice does not line up with the
    // shipped ones'.
    let odd = Terrain {
        name: "odd bumps".into(),
        surface: Surface::Bumps {
            max_height_m: 0.02,
            start_m: 0.23,
            spacing_m: 0.07,
            seed: 5,
        },
        ..Terrain::default()
    };
    for t in terrains().into_iter().chain([odd]) {
        let mut w = on(&t);
        // The engine keeps a height field's samples in single precision.
        let tol = 1e-6;
        let mut worst: f64 = 0.0;
        for i in 0..300 {
            let x = -0.5 + 3.5 * i as f64 / 299.0;
            let y = -0.4 + 0.8 * ((i * 37) % 101) as f64 / 100.0;
            let ray = w
                .ground_height_by_ray(x, y)
                .expect("the ground is under every point");
            worst = worst.max((ray - w.terrain_height(x, y)).abs());
        }
        assert!(worst <= tol, "{}: worst {worst:.2e} m", t.name);
    }
    // A 4° ramp rises tan 4° a metre.
    let ramp = terrains()
        .into_iter()
        .find(|t| t.name == "ramp-up-4")
        .unwrap();
    let mut w = on(&ramp);
    let rise =
        w.ground_height_by_ray(2.3, 0.0).unwrap() - w.ground_height_by_ray(1.3, 0.0).unwrap();
    assert!((rise - 4f64.to_radians().tan()).abs() < 1e-6, "{rise}");
}

#[test]
fn the_wall_stands_on_the_ground_and_the_sonars_ignore_the_terrain() {
    let ramp = terrains()
        .into_iter()
        .find(|t| t.name == "ramp-up-6")
        .unwrap();
    let mut w = on(&ramp);
    // The ramp rises in front of the chest's sonars; they see no echo within range.
    let no_echo = w.robot().sonar.no_echo_m;
    assert_eq!(w.sense().sonar, [no_echo, no_echo]);
    w.place_wall(0.5);
    w.run_for(0.01).unwrap();
    let s = w.sense().sonar;
    assert!(s.iter().all(|&d| d < 0.6), "{s:?}");
}

#[test]
fn a_push_delivers_its_impulse() {
    // The scheduled push against the same force (impulse over duration) set by hand
    // over the same steps: the same state, bit for bit.
    let mut a = World::new(&nao(), SimConfig::default()).unwrap();
    let mut b = World::new(&nao(), SimConfig::default()).unwrap();
    a.schedule_push(Push {
        start_s: 0.1,
        duration_s: 0.1,
        impulse_n_s: [2.0, 0.0, 0.0],
    })
    .unwrap();
    a.run_for(1.0).unwrap();
    b.run_for(0.1).unwrap();
    b.push_torso([20.0, 0.0, 0.0]);
    b.run_for(0.1).unwrap();
    b.push_torso([0.0; 3]);
    b.run_for(0.8).unwrap();
    assert_eq!(a.ground_truth().torso_pos, b.ground_truth().torso_pos);
    assert!(
        a.ground_truth().torso_pos[0] > 0.005,
        "the push moved the torso"
    );
    // A reset removes a push to come.
    a.reset();
    a.schedule_push(Push {
        start_s: 0.5,
        duration_s: 0.1,
        impulse_n_s: [5.0, 0.0, 0.0],
    })
    .unwrap();
    a.reset();
    a.run_for(1.0).unwrap();
    let mut c = World::new(&nao(), SimConfig::default()).unwrap();
    c.run_for(1.0).unwrap();
    assert_eq!(a.ground_truth().torso_pos, c.ground_truth().torso_pos);
    let bad = a.schedule_push(Push {
        start_s: 0.0,
        duration_s: 0.0,
        impulse_n_s: [1.0, 0.0, 0.0],
    });
    assert!(bad.unwrap_err().to_string().contains("push.duration_s = 0"));
}

#[test]
fn the_fall_rule_measures_from_the_ground_under_the_torso() {
    // On the flat start of a ramp down the two agree; walking down the ramp (the
    // baseline's robustness test in gait-runs) the torso ends below the start's floor
    // and stands.
    let ramp = terrains()
        .into_iter()
        .find(|t| t.name == "ramp-down-6")
        .unwrap();
    let w = on(&ramp);
    assert!((w.terrain_height(2.3, 0.0) + 2.0 * 6f64.to_radians().tan()).abs() < 1e-12);
    let truth = w.ground_truth();
    assert!(
        (truth.torso_height_m - truth.torso_pos[2]).abs() < 1e-12,
        "on the flat start"
    );
}

#[test]
fn a_bad_terrain_is_refused_with_its_field() {
    let t = Terrain {
        surface: Surface::Step {
            height_m: 0.5,
            start_m: 0.3,
        },
        ..Terrain::default()
    };
    let sim = SimConfig {
        terrain: t,
        ..SimConfig::default()
    };
    let e = World::new(&nao(), sim).err().unwrap().to_string();
    assert!(e.contains("terrain.surface.height_m = 0.5"), "{e}");
}
