//! How far odometry about the ankle and about the centre of pressure each end from
//! where the feet truly stand, over trials of a learned activity.
//!
//! `cargo run --release -p gait-runs --example odometry_error -- DIR SECONDS TRIALS`
//! runs `TRIALS` trials of the activity in `DIR` (`activity learn`'s run directory),
//! each `SECONDS` long from StandInit perturbed by up to 2° a joint (trial k's world
//! seeded k), both estimates reading the same sensors every 20 ms, and prints each
//! trial's error and the means, metres. Run from the source tree's root (it reads
//! `robots/nao/nao.toml`).

use std::path::Path;

use gait_robot::RobotModel;
use gait_runs::eval::Gait;
use gait_sim::{Odometry, SimConfig, StancePoint, World};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, dir, seconds, trials] = &args[..] else {
        return Err("usage: odometry_error DIR SECONDS TRIALS".into());
    };
    let (seconds, trials): (f64, u64) = (seconds.parse()?, trials.parse()?);
    let robot = RobotModel::load("robots/nao/nao.toml")?;
    // The sonars' wall out of the way of a walk.
    let sim = SimConfig {
        wall_distance_m: 4.0,
        ..SimConfig::default()
    };
    let mut world = World::new(&robot, sim)?;
    let mut gait = gait_runs::activity::load_activity(Path::new(dir), &robot)?;
    let steps = world.config().steps_per(gait.control_dt_s(), "dt")?;
    let chunk = world.config().steps_near(0.02);
    let mut sum = [0.0; 2];
    for k in 0..trials {
        world.reset_with_seed(k);
        world.hold_perturbed_stand(2.0, k + 100, 0.5)?;
        let start = world.ground_truth().feet_midpoint();
        gait.start(&mut world)?;
        let mut odometry = [Odometry::new(), Odometry::about(StancePoint::Pressure)];
        let s = world.sense();
        odometry.iter_mut().for_each(|o| o.update(&mut world, &s));
        let ticks = (seconds / gait.control_dt_s()).round() as usize;
        for _ in 0..ticks {
            let s = world.sense();
            gait.tick(&mut world, &s)?;
            let mut done = 0;
            while done < steps {
                let n = chunk.min(steps - done);
                world.step_n(n)?;
                done += n;
                let s = world.sense();
                odometry.iter_mut().for_each(|o| o.update(&mut world, &s));
            }
            if world.ground_truth().fell {
                break;
            }
        }
        let now = world.ground_truth().feet_midpoint();
        let moved = [now[0] - start[0], now[1] - start[1]];
        let error = odometry.map(|o| {
            let e = o.feet_moved_m();
            (e[0] - moved[0]).hypot(e[1] - moved[1])
        });
        sum = [sum[0] + error[0], sum[1] + error[1]];
        println!(
            "trial {k}: the feet moved [{:.3}, {:.3}] m; odometry about the ankle {:.3} m off, about the centre of pressure {:.3} m off",
            moved[0], moved[1], error[0], error[1]
        );
    }
    let n = trials.max(1) as f64;
    println!(
        "mean: about the ankle {:.3} m, about the centre of pressure {:.3} m",
        sum[0] / n,
        sum[1] / n
    );
    Ok(())
}
