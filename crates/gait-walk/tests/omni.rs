//! Walks by velocity (forward, sideways, turning), their feedback and their stop, on
//! the NAO's robot description (no physics).

use gait_robot::RobotModel;
use gait_walk::{
    Measured, Phase, SwingProfile, Velocity, WalkCommand, WalkEngine, WalkSettings, WalkTick,
};

fn robot() -> RobotModel {
    RobotModel::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/nao/nao.toml"
    ))
    .expect("robot loads")
}

fn forward(v: f64) -> Velocity {
    Velocity {
        forward_m_s: v,
        ..Velocity::default()
    }
}

/// Runs a command to its end, each tick fed `measured` (if any).
fn run(s: WalkSettings, cmd: WalkCommand, measured: Option<Measured>) -> Vec<WalkTick> {
    let mut e = WalkEngine::new(s, &robot()).unwrap();
    e.command(cmd).unwrap();
    let mut ticks = Vec::new();
    while e.phase() != Phase::Stopped {
        ticks.push(e.tick(measured.as_ref()));
        assert!(ticks.len() < 100_000, "never stops");
    }
    ticks
}

#[test]
fn forward_by_velocity_lands_where_the_straight_plan_does() {
    let s = WalkSettings::normal();
    let mut a = WalkEngine::new(s.clone(), &robot()).unwrap();
    let mut b = WalkEngine::new(s, &robot()).unwrap();
    let straight = a.command(WalkCommand::Duration(3.0)).unwrap().clone();
    let omni = b
        .command(WalkCommand::Velocity(forward(0.1), 3.0))
        .unwrap()
        .clone();
    assert_eq!(straight.steps.len(), omni.steps.len());
    for (p, q) in straight.steps.iter().zip(&omni.steps) {
        assert_eq!((p.foot, p.start_s), (q.foot, q.start_s));
        let d = (p.to.x - q.to.x).hypot(p.to.y - q.to.y);
        assert!(d < 1e-12 && q.to.yaw == 0.0, "{p:?} vs {q:?}");
    }
}

#[test]
fn sideways_steps_lead_with_the_left_foot_and_never_close_in() {
    let left = Velocity {
        left_m_s: 0.12,
        ..Velocity::default()
    };
    let s = WalkSettings::normal();
    let mut e = WalkEngine::new(s.clone(), &robot()).unwrap();
    let plan = e.command(WalkCommand::Velocity(left, 4.0)).unwrap().clone();
    assert_eq!(plan.steps[0].foot, gait_robot::Side::Left);
    let mut feet = plan.start;
    for st in &plan.steps {
        feet[usize::from(st.foot == gait_robot::Side::Right)] = st.to;
        let sep = feet[0].y - feet[1].y;
        assert!(
            sep >= s.foot_separation_m - 1e-12,
            "{sep} m at {}",
            st.start_s
        );
    }
    let end = plan.feet_after();
    let moved = 0.5 * (end[0].y + end[1].y);
    // Every advancing step's share of the path, 0.12 m/s for one period each, and
    // the half share the leading foot steps out by, which the closing step keeps.
    let share = 0.12 * s.step_period_s;
    let want = share * (plan.steps.len() - 1) as f64 + 0.5 * share;
    assert!((moved - want).abs() < 1e-9, "{moved} vs {want}");
}

#[test]
fn turning_in_place_turns_the_feet_by_the_rate() {
    let s = WalkSettings::turn();
    let rate = s.velocity.unwrap().turn_rad_s;
    let ticks = run(
        s.clone(),
        WalkCommand::Velocity(s.velocity.unwrap(), 4.0),
        None,
    );
    let last = ticks.last().unwrap();
    let yaw = 0.5 * (last.feet[0].place.yaw + last.feet[1].place.yaw);
    let plan_steps = ((4.0 - 0.1 - 0.6) / s.step_period_s + 1e-9).floor() - 1.0;
    let want = rate * s.step_period_s * plan_steps;
    assert!((yaw - want).abs() < 1e-9, "{yaw} vs {want}");
    assert!(ticks.iter().all(|t| t.reachable && t.clamped.is_empty()));
}

#[test]
fn heading_feedback_steers_against_a_measured_turn() {
    // A robot that stands 0.1 rad to the left of whatever its plan says: the plan
    // turns its feet to the right until the robot heads along the command again.
    let walk = |gain: f64| {
        let mut s = WalkSettings::steady();
        s.feedback.heading_gain = gain;
        let mut e = WalkEngine::new(s.clone(), &robot()).unwrap();
        e.command(WalkCommand::Velocity(s.velocity.unwrap(), 6.0))
            .unwrap();
        let mut planned = 0.0;
        let mut turns = Vec::new();
        while e.phase() != Phase::Stopped {
            let m = Measured {
                yaw: planned + 0.1,
                ..Measured::default()
            };
            let t = e.tick(Some(&m));
            planned = 0.5 * (t.feet[0].place.yaw + t.feet[1].place.yaw);
            turns.push(planned);
        }
        turns
    };
    let steered = walk(0.5);
    let last = *steered.last().unwrap();
    assert!((last + 0.1).abs() < 0.005, "feet turned to {last} rad");
    // Never by more than max_heading_step_rad (0.1) a step, and never past -0.1.
    assert!(steered.iter().all(|y| *y > -0.1 - 1e-9), "overshoot");
    // Without the gain the same robot is not steered.
    assert!(walk(0.0).iter().all(|y| *y == 0.0));
}

#[test]
fn gyro_balance_turns_the_support_ankle_against_a_forward_pitch() {
    let r = robot();
    let ankle = r.joint("LAnklePitch").unwrap();
    let s = WalkSettings::steady();
    let cmd = WalkCommand::Velocity(s.velocity.unwrap(), 2.0);
    let pitching = Measured {
        gyro: [0.0, 1.0, 0.0],
        ..Measured::default()
    };
    let still = run(s.clone(), cmd, Some(Measured::default()));
    let tipped = run(s.clone(), cmd, Some(pitching));
    // At the start double support, the left foot is down: after n ticks the filtered
    // rate is 1 - 0.6^n, times the 0.05 gain.
    let k = 15;
    let want = 0.05 * (1.0 - s.feedback.gyro_filter.powi(k as i32 + 1));
    let got = tipped[k].joints[ankle] - still[k].joints[ankle];
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
}

#[test]
fn a_stop_closes_the_feet_at_the_next_step() {
    let s = WalkSettings::quick();
    let mut e = WalkEngine::new(s.clone(), &robot()).unwrap();
    e.command(WalkCommand::Velocity(s.velocity.unwrap(), 20.0))
        .unwrap();
    let mut ticks = 0;
    while ticks < 150 {
        e.tick(None);
        ticks += 1;
    }
    let long = e.plan().unwrap().duration();
    assert!(e.stop());
    let plan = e.plan().unwrap().clone();
    assert!(
        plan.duration() < long && plan.duration() < 3.0,
        "{}",
        plan.duration()
    );
    let end = plan.feet_after();
    assert!((end[0].x - end[1].x).abs() < 1e-12);
    assert!((end[0].y - end[1].y - s.foot_separation_m).abs() < 1e-12);
    assert!(!e.stop(), "already closing");
    // A straight walk has no stop.
    let mut straight = WalkEngine::new(WalkSettings::normal(), &robot()).unwrap();
    straight.command(WalkCommand::Duration(5.0)).unwrap();
    straight.tick(None);
    straight.tick(None);
    assert!(!straight.stop());
}

#[test]
fn the_cubic_swing_asks_less_joint_speed_than_minimum_jerk() {
    let peak = |profile: SwingProfile| {
        let s = WalkSettings {
            swing_profile: profile,
            ..WalkSettings::quick()
        };
        let ticks = run(
            s.clone(),
            WalkCommand::Velocity(s.velocity.unwrap(), 3.0),
            None,
        );
        let mut fastest = 0.0f64;
        for (a, b) in ticks.iter().zip(&ticks[1..]) {
            for j in a.joints.ids() {
                fastest = fastest.max((b.joints[j] - a.joints[j]).abs() / s.dt_s);
            }
        }
        fastest
    };
    let (mj, cubic) = (peak(SwingProfile::MinimumJerk), peak(SwingProfile::Cubic));
    eprintln!("peak target speed: minimum jerk {mj:.2}, cubic {cubic:.2} rad/s");
    // The quick walk's 0.08 m steps within the pitch joints' 6.40 rad/s rating (data
    // sheet §2.1) only with the cubic swing.
    assert!(cubic < 6.40 && mj > 6.40, "{mj} {cubic}");
}

#[test]
fn velocity_settings_are_checked_against_a_step() {
    let s = WalkSettings {
        velocity: Some(forward(0.25)),
        ..WalkSettings::normal()
    };
    let e = s.validate().unwrap_err().to_string();
    assert!(
        e.contains("velocity.forward_m_s") && e.contains("0.25"),
        "{e}"
    );
    let mut e = WalkEngine::new(WalkSettings::normal(), &robot()).unwrap();
    assert!(e.command(WalkCommand::Velocity(forward(0.1), 0.5)).is_err());
    let toml = "[velocity]\nleft_m_s = 0.1\n[feedback]\nheading_gain = 0.5\n";
    let s: WalkSettings = toml::from_str(toml).unwrap();
    assert_eq!(s.velocity.unwrap().left_m_s, 0.1);
    assert!(s.needs_measured());
    assert!(!WalkSettings::normal().needs_measured() && !WalkSettings::fast().needs_measured());
}
