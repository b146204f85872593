//! Steps timed by the FSRs (`touchdown`): an early load ends a swing, a late foot
//! holds the plan, and the legs' encoders measure the ground (no physics: the loads
//! and encoders are made up from the plan).

use gait_robot::{Joints, RobotModel};
use gait_walk::{
    FootPressure, Measured, Phase, TouchdownSettings, Velocity, WalkCommand, WalkEngine,
    WalkSettings, WalkTick,
};

fn robot() -> RobotModel {
    RobotModel::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/nao/nao.toml"
    ))
    .expect("robot loads")
}

fn steady(touchdown: bool) -> WalkSettings {
    WalkSettings {
        touchdown: TouchdownSettings {
            enabled: touchdown,
            ground_from_legs: true,
            ..TouchdownSettings::default()
        },
        ..WalkSettings::steady()
    }
}

/// 20 N on each foot that `loaded` says is loaded.
fn loads(loaded: [bool; 2], joints: Option<Joints<f64>>) -> Measured {
    let foot = |on: bool| {
        on.then_some(FootPressure {
            cop: [0.0; 2],
            force_n: 20.0,
        })
    };
    Measured {
        feet: loaded.map(foot),
        joints,
        ..Measured::default()
    }
}

/// A walk of 3 s by velocity; each tick's loads from the tick before (`loaded` of
/// its feet) and, as encoders, the targets of the tick before.
fn walk(s: WalkSettings, loaded: impl Fn(&WalkTick) -> [bool; 2]) -> (Vec<WalkTick>, WalkEngine) {
    let mut e = WalkEngine::new(s, &robot()).unwrap();
    let v = Velocity {
        forward_m_s: 0.1,
        ..Velocity::default()
    };
    e.command(WalkCommand::Velocity(v, 3.0)).unwrap();
    let mut ticks: Vec<WalkTick> = Vec::new();
    while e.phase() != Phase::Stopped {
        let m = match ticks.last() {
            Some(t) => loads(loaded(t), Some(t.joints)),
            None => loads([true; 2], None),
        };
        ticks.push(e.tick(Some(&m)));
        assert!(ticks.len() < 10_000, "never stops");
    }
    (ticks, e)
}

fn steps(e: &WalkEngine) -> u32 {
    e.plan().unwrap().steps.len() as u32
}

#[test]
fn a_load_at_half_the_swing_ends_every_step_early() {
    let (timed, e) = walk(steady(true), |_| [true; 2]);
    let (clock, _) = walk(steady(false), |_| [true; 2]);
    let n = steps(&e);
    assert_eq!(e.touchdowns().early, n);
    // Half of each 0.267 s swing, 13 ticks give or take the tick grid, is skipped.
    let saved = (clock.len() - timed.len()) as u32;
    assert!(
        (12 * n..=14 * n).contains(&saved),
        "{saved} ticks of {n} steps"
    );
}

#[test]
fn a_foot_that_never_lands_holds_each_step_for_the_longest_wait() {
    let s = steady(true);
    let wait = (s.touchdown.max_wait_s / s.dt_s).round() as usize;
    let (held, e) = walk(s, |t| t.feet.map(|f| !f.swinging));
    let (clock, _) = walk(steady(false), |t| t.feet.map(|f| !f.swinging));
    let n = steps(&e);
    assert_eq!(e.touchdowns().missed, n);
    assert_eq!(held.len(), clock.len() + n as usize * wait);
    // Held, the foot's target sank below the floor before the plan went on.
    let lowest = held
        .iter()
        .flat_map(|t| t.feet.map(|f| f.height_m))
        .fold(0.0, f64::min);
    assert!(lowest < -0.004, "{lowest}");
}

#[test]
fn servos_that_follow_their_targets_measure_a_flat_floor() {
    // Each foot lands when its planned height is down (the feet of the plan's
    // own flat floor), and the encoders read the targets: the ground stays flat.
    let (_, e) = walk(steady(true), |t| t.feet.map(|f| f.height_m <= 1e-9));
    let c = e.touchdowns();
    assert_eq!((c.early + c.late, c.missed), (steps(&e), 0), "{c:?}");
    for g in e.ground_m() {
        assert!(g.abs() < 1e-6, "{:?}", e.ground_m());
    }
}

#[test]
fn without_the_timing_the_loads_change_nothing() {
    let a = walk(steady(false), |_| [true; 2]).0;
    let b = walk(steady(false), |t| t.feet.map(|f| !f.swinging)).0;
    assert_eq!(a, b);
}
