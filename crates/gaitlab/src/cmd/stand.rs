//! `gaitlab stand`: the robot standing in StandInit, and what its sensors say.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use gait_runs::prelude::{SimConfig, World};
use serde::Serialize;

/// Options of `gaitlab stand`.
#[derive(clap::Args, Debug)]
pub struct StandArgs {
    /// Simulated seconds to stand.
    #[arg(long, default_value_t = 5.0)]
    seconds: f64,
    /// Distance from the torso to the wall ahead, metres.
    #[arg(long, default_value_t = 0.5)]
    wall_distance: f64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct StandReport {
    robot: String,
    engine: String,
    mass_kg: f64,
    fsr_total_n: f64,
    fsr_n: [f64; 8],
    zmp_left_cm: Option<[f64; 2]>,
    zmp_right_cm: Option<[f64; 2]>,
    cop_world_cm: Option<[f64; 2]>,
    torso_angle_deg: [f64; 2],
    torso_yaw_deg: f64,
    gyro_rad_s: [f64; 3],
    accelerometer_m_s2: [f64; 3],
    sonar_m: [f64; 2],
    wall_distance_m: f64,
    torso_height_m: f64,
    joint_deg: std::collections::BTreeMap<String, f64>,
    fell: bool,
    sim_seconds: f64,
    wall_seconds: f64,
    realtime_factor: f64,
}

/// Runs `gaitlab stand`.
pub fn run(robot_path: &Path, args: &StandArgs) -> Result<()> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 3600.0) {
        bail!(
            "--seconds {} is invalid: give a duration in (0, 3600] s",
            args.seconds
        );
    }
    let robot = super::load_robot(robot_path)?;
    let config = SimConfig {
        wall_distance_m: args.wall_distance,
        ..SimConfig::default()
    };
    let mut world = World::new(&robot, config).context("building the simulated world")?;
    let start = Instant::now();
    world.run_for(args.seconds)?;
    let wall_seconds = start.elapsed().as_secs_f64();
    let s = world.sense();
    let truth = world.ground_truth();
    let cm = |z: Option<[f64; 2]>| z.map(|[x, y]| [x * 100.0, y * 100.0]);
    let mut fsr_n = [0.0; 8];
    fsr_n[..4].copy_from_slice(&s.fsr[0].0);
    fsr_n[4..].copy_from_slice(&s.fsr[1].0);
    let report = StandReport {
        robot: robot.name.clone(),
        engine: World::engine_version(),
        mass_kg: world.robot_mass_kg(),
        fsr_total_n: s.fsr_total(),
        fsr_n,
        zmp_left_cm: cm(s.zmp[0]),
        zmp_right_cm: cm(s.zmp[1]),
        cop_world_cm: cm(truth.cop),
        torso_angle_deg: [s.imu.angle_x.to_degrees(), s.imu.angle_y.to_degrees()],
        torso_yaw_deg: s.imu.yaw.to_degrees(),
        gyro_rad_s: s.imu.gyro,
        accelerometer_m_s2: s.imu.accelerometer,
        sonar_m: s.sonar,
        wall_distance_m: truth.wall_distance_m,
        torso_height_m: truth.torso_pos[2],
        // Degrees; a normalised joint (a hand's opening) as it is.
        joint_deg: robot.joint_map(&s.joints.map(|j, v| {
            if robot.joints.is_normalised(j) {
                v
            } else {
                v.to_degrees()
            }
        })),
        fell: truth.fell,
        sim_seconds: world.time(),
        wall_seconds,
        realtime_factor: world.time() / wall_seconds.max(1e-9),
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn print_table(r: &StandReport) {
    let opt = |z: Option<[f64; 2]>| {
        z.map_or("no contact".to_owned(), |[x, y]| {
            format!("x {x:+6.2}  y {y:+6.2}")
        })
    };
    outln!(
        "{} standing in StandInit for {:.2} s ({})",
        r.robot,
        r.sim_seconds,
        r.engine
    );
    outln!(
        "  mass                 {:8.3} kg  (m g = {:.2} N)",
        r.mass_kg,
        r.mass_kg * 9.81
    );
    outln!(
        "  FSR total            {:8.2} N   {}",
        r.fsr_total_n,
        if r.fell { "FELL" } else { "standing" }
    );
    let names = ["FL", "FR", "RL", "RR"];
    for (foot, off) in [("left ", 0), ("right", 4)] {
        let v: Vec<String> = (0..4)
            .map(|k| format!("{} {:5.2}", names[k], r.fsr_n[off + k]))
            .collect();
        outln!("  FSR {foot} (N)        {}", v.join("  "));
    }
    outln!("  ZMP left  (cm)       {}", opt(r.zmp_left_cm));
    outln!("  ZMP right (cm)       {}", opt(r.zmp_right_cm));
    outln!("  CoP world (cm)       {}", opt(r.cop_world_cm));
    outln!(
        "  TorsoAngleX/Y (deg)  {:+6.2} {:+6.2}   yaw {:+6.2}",
        r.torso_angle_deg[0],
        r.torso_angle_deg[1],
        r.torso_yaw_deg
    );
    outln!(
        "  accelerometer (m/s2) {:+6.2} {:+6.2} {:+6.2}",
        r.accelerometer_m_s2[0],
        r.accelerometer_m_s2[1],
        r.accelerometer_m_s2[2]
    );
    outln!(
        "  sonar L/R (m)        {:6.2} {:6.2}   (wall {:.3} m from the torso)",
        r.sonar_m[0],
        r.sonar_m[1],
        r.wall_distance_m
    );
    outln!("  torso height (m)     {:6.3}", r.torso_height_m);
    outln!(
        "  speed                {:.0}x real time ({:.3} s of wall time)",
        r.realtime_factor,
        r.wall_seconds
    );
}
