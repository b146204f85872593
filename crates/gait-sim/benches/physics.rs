//! Physics speed of the full NAO: steps per second at 2 ms (on the flat floor, by a
//! ramp, on a height field of bumps), reset and thaw time, and one sensor read; and of every
//! other robot of `robots/` standing on the flat floor (`step_x100_standing_ROBOT`).
//!
//! Run with `cargo bench -p gait-sim --bench physics`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use gait_robot::RobotModel;
use gait_sim::{SimConfig, Terrain, World};

fn world() -> World {
    on(Terrain::default())
}

fn on(terrain: Terrain) -> World {
    robot_on("nao", terrain)
}

fn robot_on(name: &str, terrain: Terrain) -> World {
    let toml =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../robots/{name}/{name}.toml"));
    let robot = RobotModel::load(&toml).expect("the robot file loads");
    let sim = SimConfig {
        terrain,
        ..SimConfig::default()
    };
    World::new(&robot, sim).expect("the robot's world builds")
}

/// The robots of `robots/` other than the NAO.
fn other_robots() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let mut names: Vec<String> = std::fs::read_dir(root)
        .expect("robots/")
        .filter_map(|e| {
            let path = e.ok()?.path();
            path.is_dir()
                .then(|| path.file_name()?.to_str().map(str::to_owned))?
        })
        .filter(|n| n != "nao")
        .collect();
    names.sort();
    names
}

/// A shipped terrain of `terrains/`.
fn shipped(name: &str) -> Terrain {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../terrains/{name}.toml"));
    toml::from_str(&std::fs::read_to_string(file).expect("the terrain file")).expect("a terrain")
}

fn physics(c: &mut Criterion) {
    let mut w = world();
    let mut group = c.benchmark_group("physics");
    // 100 steps of standing per iteration; steps/s = 100 / time.
    group.throughput(criterion::Throughput::Elements(100));
    group.bench_function("step_x100_standing", |b| {
        b.iter(|| {
            w.reset();
            w.step_n(100).unwrap();
        })
    });
    // The same 100 steps with the servo targets ramped to StandInit over all of them
    // (World::set_targets_ramped): the ramp's cost a step.
    let stand = w.robot().stand_init;
    group.bench_function("step_x100_standing_targets_ramped", |b| {
        b.iter(|| {
            w.reset();
            w.set_targets_ramped(&stand, 100.0 * w.config().timestep_s);
            w.step_n(100).unwrap();
        })
    });
    // The same standing on other ground: the feet on the flat start beside a ramp's
    // boxes, and on the height field of bumps (its level first lattice cell).
    for name in ["ramp-up-4", "bumps-1cm"] {
        let mut t = on(shipped(name));
        group.bench_function(format!("step_x100_standing_{name}"), |b| {
            b.iter(|| {
                t.reset();
                t.step_n(100).unwrap();
            })
        });
    }
    for name in other_robots() {
        let mut r = robot_on(&name, Terrain::default());
        group.bench_function(format!("step_x100_standing_{name}"), |b| {
            b.iter(|| {
                r.reset();
                r.step_n(100).unwrap();
            })
        });
    }
    group.finish();
    c.bench_function("reset", |b| b.iter(|| w.reset()));
    // Putting back a state copied whole (`mj_copyData`): what a start pose reached
    // once costs each later episode, against 1.5 s of physics (750 steps) to reach
    // it again.
    w.reset();
    w.step_n(10).unwrap();
    let frozen = w.freeze();
    c.bench_function("thaw", |b| b.iter(|| w.thaw(black_box(&frozen))));
    w.reset();
    w.step_n(10).unwrap();
    c.bench_function("sense", |b| b.iter(|| black_box(w.sense())));
    c.bench_function("ground_truth", |b| b.iter(|| black_box(w.ground_truth())));
    let s = w.sense();
    c.bench_function("sonar_lead_over_feet", |b| {
        b.iter(|| black_box(w.sonar_lead_over_feet_m(&s)))
    });
    // The torso's height over the feet, forward kinematics of the readings: what a
    // walk environment adds to each action's info.
    c.bench_function("torso_over_feet", |b| {
        b.iter(|| black_box(w.torso_over_feet_m(&s)))
    });
    let mut odometry = gait_sim::Odometry::new();
    c.bench_function("odometry_update", |b| {
        b.iter(|| {
            odometry.update(&mut w, &s);
            black_box(odometry.forward_m())
        })
    });
    let mut odometry = gait_sim::Odometry::about(gait_sim::StancePoint::Pressure);
    c.bench_function("odometry_update_pressure", |b| {
        b.iter(|| {
            odometry.update(&mut w, &s);
            black_box(odometry.forward_m())
        })
    });
}

criterion_group!(benches, physics);
criterion_main!(benches);
