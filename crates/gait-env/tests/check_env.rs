//! Every environment of this crate passes `check_env`, and `check_env` catches
//! the faults it is meant to catch.

use gait_env::classic::{CartPole, Pendulum, cartpole_v1, pendulum_v1};
use gait_env::{
    ActionMask, BoxSpace, CheckError, Discrete, Env, EnvError, EnvId, Reward, Step, TimeLimit,
    check_env,
};

#[test]
fn cartpole_v1_passes_check_env() {
    let mut env = cartpole_v1();
    let report = check_env(&mut env, 7, 600).unwrap();
    assert!(
        report.episodes > 1,
        "random play must end episodes: {report:?}"
    );
    assert_eq!(report.steps, 601);
    assert_eq!(report.refused_actions, 600);
}

#[test]
fn bare_cartpole_passes_check_env() {
    check_env(&mut CartPole::new(), 1, 200).unwrap();
}

#[test]
fn pendulum_v1_passes_check_env() {
    let report = check_env(&mut pendulum_v1(), 5, 450).unwrap();
    assert_eq!(report.episodes, 3, "200-step episodes: {report:?}");
    // Each step probes a wrong length, a NaN and both bounds passed.
    assert_eq!(report.refused_actions, 450 * 4);
    check_env(&mut Pendulum::new(), 6, 100).unwrap();
}

/// A counter on a line whose right end is masked; faults are switched on to
/// show that `check_env` notices each of them.
#[derive(Clone)]
struct Line {
    id: EnvId,
    space: BoxSpace,
    actions: Discrete,
    pos: i32,
    fault: Fault,
    calls: u64,
}

#[derive(Clone, Copy, PartialEq)]
enum Fault {
    None,
    AcceptsMasked,
    LeavesSpace,
    NotSeeded,
}

impl Line {
    fn new(fault: Fault) -> Self {
        Self {
            id: EnvId::new("Line", 0),
            space: BoxSpace::new(vec![0.0], vec![5.0]),
            actions: Discrete::new(2),
            pos: 0,
            fault,
            calls: 0,
        }
    }
}

impl Env for Line {
    type Info = ();
    fn id(&self) -> &EnvId {
        &self.id
    }
    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }
    type Space = Discrete;
    fn action_space(&self) -> &Discrete {
        &self.actions
    }
    fn action_mask(&self) -> ActionMask {
        ActionMask::from_allowed(vec![self.pos > 0, self.pos < 5])
    }
    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        self.calls += 1;
        self.pos = if self.fault == Fault::NotSeeded {
            (self.calls % 3) as i32
        } else {
            0
        };
        Ok(vec![self.pos as f32])
    }
    fn step(&mut self, action: usize) -> Result<Step<()>, EnvError> {
        if action >= 2 {
            return Err(EnvError::ActionOutOfRange {
                action,
                n_actions: 2,
            });
        }
        if !self.action_mask().is_allowed(action) && self.fault != Fault::AcceptsMasked {
            return Err(EnvError::MaskedAction { action });
        }
        self.pos += if action == 1 { 1 } else { -1 };
        let shown = if self.fault == Fault::LeavesSpace {
            self.pos * 2
        } else {
            self.pos
        };
        Ok(Step {
            observation: vec![shown as f32],
            reward: Reward::new().with("goal", f32::from(u8::from(self.pos == 5))),
            terminated: self.pos == 5,
            truncated: false,
            info: (),
        })
    }
}

#[test]
fn a_correct_masked_env_passes() {
    let report = check_env(&mut TimeLimit::new(Line::new(Fault::None), 20), 3, 300).unwrap();
    assert!(
        report.refused_actions > 300,
        "masked actions must be probed: {report:?}"
    );
}

#[test]
fn accepting_a_masked_action_is_caught() {
    let err = check_env(&mut Line::new(Fault::AcceptsMasked), 3, 300).unwrap_err();
    assert!(
        matches!(err, CheckError::AcceptedRefusedAction { ref action, .. } if action == "0"),
        "{err}"
    );
}

#[test]
fn leaving_the_space_is_caught() {
    let err = check_env(
        &mut TimeLimit::new(Line::new(Fault::LeavesSpace), 20),
        3,
        300,
    )
    .unwrap_err();
    assert!(matches!(err, CheckError::OutsideSpace { .. }), "{err}");
}

#[test]
fn ignoring_the_seed_is_caught() {
    let err = check_env(&mut TimeLimit::new(Line::new(Fault::NotSeeded), 20), 3, 300).unwrap_err();
    assert!(
        matches!(err, CheckError::NotDeterministic { step: 0, .. }),
        "{err}"
    );
}
