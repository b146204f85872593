//! How far can a pose library carry the robot with short repeated sequences?
//!
//! Tries every cycle of 2 to `--max-length` poses (3 by default, at most 4;
//! consecutive poses differ, also from the last back to the first; rotations of a cycle
//! are tried once) of a library's poses, or of those `--ids 13,14,...` names, at
//! each action time (`--action-times 0.10,0.15,0.20,0.25` by default): from StandInit,
//! send the poses in turn, each for one action time, for `--seconds` (5 by default),
//! and measure by ground truth the forward distance, whether the robot fell and the
//! largest yaw. It prints, per action time, the cycles that went furthest without
//! falling or leaving the +-10 degree line. This bounds what level 2 can find with
//! short patterns; it is a measurement, not a learner (it reads ground truth). The
//! cycles are shared between two threads, a world each.
//!
//! `cargo run --release -p gait-tasks --example cycles -- LIBRARY [--seconds S] [--top N]
//! [--ids I,J,..] [--max-length L] [--action-times T,..]`
//!
//! With `--show 1,4,7 --action-time 0.15` it runs that one cycle instead and prints,
//! after each pose, each foot's load and forward position (ground truth, from the
//! start position of the torso): a foot that leaves the ground reads no load, a foot
//! that slides moves while it carries load.

use std::path::Path;

use gait_robot::{Joints, RobotModel};
use gait_sim::{SimConfig, World};
use gait_tasks::PoseLibrary;

mod common;
use common::arg;

/// What one cycle did.
struct Outcome {
    /// Indices into the library's poses.
    cycle: Vec<usize>,
    distance_m: f64,
    fell: bool,
    max_yaw_deg: f64,
    time_to_8cm_s: Option<f64>,
}

fn run(
    world: &mut World,
    poses: &[Joints<f64>],
    cycle: &[usize],
    dt_s: f64,
    seconds: f64,
) -> Outcome {
    world.reset();
    let start_x = world.ground_truth().torso_pos[0];
    let steps = world
        .config()
        .steps_per(dt_s, "action time")
        .expect("a multiple of the step");
    let mut out = Outcome {
        cycle: cycle.to_vec(),
        distance_m: 0.0,
        fell: false,
        max_yaw_deg: 0.0,
        time_to_8cm_s: None,
    };
    let calls = (seconds / dt_s).round() as usize;
    for k in 0..calls {
        world.set_targets_clamped(&poses[cycle[k % cycle.len()]]);
        if world.step_n(steps).is_err() {
            out.fell = true;
            break;
        }
        let truth = world.ground_truth();
        out.distance_m = truth.torso_pos[0] - start_x;
        out.max_yaw_deg = out.max_yaw_deg.max(truth.yaw.abs().to_degrees());
        if out.time_to_8cm_s.is_none() && out.distance_m >= 0.08 {
            out.time_to_8cm_s = Some((k + 1) as f64 * dt_s);
        }
        if truth.fell {
            out.fell = true;
            break;
        }
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(library) = args.get(1).filter(|a| !a.starts_with("--")) else {
        eprintln!("usage: cycles LIBRARY [--seconds S] [--top N]");
        std::process::exit(2);
    };
    let seconds: f64 = arg(&args, "--seconds", 5.0);
    let top: usize = arg(&args, "--top", 5);
    let toml = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml");
    let robot = RobotModel::load(toml).expect("robots/nao/nao.toml loads");
    let lib = PoseLibrary::load(Path::new(library), &robot).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    let poses: Vec<Joints<f64>> = lib
        .pose
        .iter()
        .map(|p| p.targets(&robot).expect("library targets"))
        .collect();
    if let Some(show) = args
        .iter()
        .position(|a| a == "--show")
        .and_then(|i| args.get(i + 1))
    {
        let cycle: Vec<usize> = show
            .split(',')
            .map(|t| {
                let id: u8 = t.trim().parse().expect("pose ids");
                lib.pose
                    .iter()
                    .position(|p| p.id == id)
                    .unwrap_or_else(|| panic!("the library has no pose {id}"))
            })
            .collect();
        let dt: f64 = arg(&args, "--action-time", 0.15);
        let mut world = World::new(&robot, SimConfig::default()).expect("the world builds");
        world.reset();
        let steps = world
            .config()
            .steps_per(dt, "action time")
            .expect("a multiple of the step");
        let x0 = world.ground_truth().torso_pos[0];
        println!("  t s  pose  torso cm  L load N  L foot cm  R load N  R foot cm  yaw deg");
        for k in 0..(seconds / dt).round() as usize {
            let id = cycle[k % cycle.len()];
            world.set_targets_clamped(&poses[id]);
            world.step_n(steps).expect("stable");
            let t = world.ground_truth();
            let foot = |f: usize| {
                let load = t.foot_cop[f].map_or(0.0, |(_, n)| n);
                format!("{load:8.1}  {:9.2}", (t.foot_pos[f][0] - x0) * 100.0)
            };
            println!(
                "{:5.2}  {:4}  {:8.2}  {}  {}  {:7.1}",
                (k + 1) as f64 * dt,
                lib.pose[id].id,
                (t.torso_pos[0] - x0) * 100.0,
                foot(0),
                foot(1),
                t.yaw.to_degrees()
            );
            if t.fell {
                println!("fell");
                break;
            }
        }
        return;
    }
    let list = |name: &str| -> Option<Vec<String>> {
        let i = args.iter().position(|a| a == name)?;
        Some(
            args.get(i + 1)?
                .split(',')
                .map(|t| t.trim().to_owned())
                .collect(),
        )
    };
    let ids: Option<Vec<u8>> =
        list("--ids").map(|v| v.iter().map(|t| t.parse().expect("pose ids")).collect());
    let candidates: Vec<usize> = (0..poses.len())
        .filter(|&i| ids.as_ref().is_none_or(|ids| ids.contains(&lib.pose[i].id)))
        .collect();
    let max_length: usize = arg(&args, "--max-length", 3).clamp(2, 4);
    let action_times: Vec<f64> = list("--action-times").map_or(vec![0.10, 0.15, 0.20, 0.25], |v| {
        v.iter().map(|t| t.parse().expect("action times")).collect()
    });
    // Every sequence of distinct-neighbour poses (cyclically) that begins with its
    // smallest index: each rotation once (a 4-cycle that holds its smallest pose twice,
    // both of its rotations).
    let mut cycles: Vec<Vec<usize>> = Vec::new();
    let mut stack: Vec<Vec<usize>> = candidates.iter().map(|&a| vec![a]).collect();
    while let Some(c) = stack.pop() {
        if c.len() >= 2 && c[c.len() - 1] != c[0] {
            cycles.push(c.clone());
        }
        if c.len() < max_length {
            for &p in &candidates {
                if p >= c[0] && p != c[c.len() - 1] {
                    let mut longer = c.clone();
                    longer.push(p);
                    stack.push(longer);
                }
            }
        }
    }
    cycles.sort();
    for dt in action_times {
        let half = cycles.len().div_ceil(2);
        let mut outcomes: Vec<Outcome> = std::thread::scope(|scope| {
            let handles: Vec<_> = cycles
                .chunks(half.max(1))
                .map(|part| {
                    let (robot, poses) = (&robot, &poses);
                    scope.spawn(move || {
                        let mut world =
                            World::new(robot, SimConfig::default()).expect("the world builds");
                        part.iter()
                            .map(|c| run(&mut world, poses, c, dt, seconds))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("a search thread"))
                .collect()
        });
        let tried = outcomes.len();
        outcomes.retain(|o| !o.fell && o.max_yaw_deg <= 10.0);
        outcomes.sort_by(|a, b| b.distance_m.total_cmp(&a.distance_m));
        println!(
            "action time {dt:.2} s: {tried} cycles, {} stand and stay within 10 deg",
            outcomes.len()
        );
        for o in outcomes.iter().take(top) {
            println!(
                "  poses {:?}: {:.1} cm in {seconds} s ({:.2} cm/s), 8 cm at {}, yaw {:.1} deg",
                o.cycle.iter().map(|&i| lib.pose[i].id).collect::<Vec<_>>(),
                o.distance_m * 100.0,
                o.distance_m * 100.0 / seconds,
                o.time_to_8cm_s
                    .map_or("never".to_owned(), |t| format!("{t:.2} s")),
                o.max_yaw_deg
            );
        }
    }
}
