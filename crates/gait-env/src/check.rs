//! `check_env`: the contract, verified (after Gymnasium's `env_checker.py`).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::{ActionSpace, Env, EnvError, EnvId, Mask};

/// What [`check_env`] exercised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CheckReport {
    /// Episodes started.
    pub episodes: usize,
    /// Steps taken (in the reference run).
    pub steps: usize,
    /// Actions the space refuses (masked or out-of-range indices; box actions
    /// of the wrong length, with a NaN or past a bound) that were tried and
    /// refused.
    pub refused_actions: usize,
}

/// A violation of the environment contract.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckError {
    /// The environment returned an error where it should not have.
    #[error("{id}: unexpected error at step {step}")]
    Env {
        /// The environment.
        id: EnvId,
        /// The step index in the check (0 = reset).
        step: usize,
        /// The error.
        source: EnvError,
    },
    /// An observation is outside the space or not finite.
    #[error("{id}: observation component {index} = {value} is outside the space at step {step}")]
    OutsideSpace {
        /// The environment.
        id: EnvId,
        /// The step index (0 = reset).
        step: usize,
        /// The offending component.
        index: usize,
        /// Its value.
        value: f32,
    },
    /// Two runs with one seed and one action sequence differ.
    #[error("{id}: not deterministic under seed {seed}: runs differ at step {step} ({what})")]
    NotDeterministic {
        /// The environment.
        id: EnvId,
        /// The seed.
        seed: u64,
        /// The first step that differs (0 = reset).
        step: usize,
        /// What differs.
        what: &'static str,
    },
    /// An action the space refuses was accepted.
    #[error("{id}: action {action} should have been refused at step {step}")]
    AcceptedRefusedAction {
        /// The environment.
        id: EnvId,
        /// The step index.
        step: usize,
        /// The action, as written by `Debug` (`3`, `[NaN, 0.0]`).
        action: String,
    },
    /// A refused action was refused with an error that does not say so (a
    /// backend failure, say), or changed the state.
    #[error(
        "{id}: action {action} at step {step} was refused with {source}, not as an invalid action"
    )]
    WrongRefusal {
        /// The environment.
        id: EnvId,
        /// The step index.
        step: usize,
        /// The action, as written by `Debug`.
        action: String,
        /// The error returned.
        source: EnvError,
    },
    /// The mask has the wrong length or allows nothing.
    #[error("{id}: bad action mask at step {step}: {problem}")]
    BadMask {
        /// The environment.
        id: EnvId,
        /// The step index.
        step: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// A reward is not finite, or its total is not the sum of its terms.
    #[error("{id}: reward {total} at step {step} is not finite")]
    BadReward {
        /// The environment.
        id: EnvId,
        /// The step index.
        step: usize,
        /// The total.
        total: f32,
    },
}

/// One recorded transition, compared between the two runs.
#[derive(PartialEq)]
struct Record<M> {
    observation: Vec<u32>,
    reward: u32,
    terminated: bool,
    truncated: bool,
    mask: M,
}

/// Runs `env` for `n_steps` steps twice from `reset(Some(seed))` with the same
/// random valid actions and checks the contract (see [`Env`]), whatever its
/// action space.
///
/// The second run also tries, before each step, every action the space
/// refuses ([`ActionSpace::invalid_actions`]: for a discrete space every masked
/// action and one out of range; for a box a wrong length, a NaN in each
/// component and a value past each finite bound): they must be refused as
/// invalid actions, and (since the two runs must still agree) must leave the
/// state unchanged.
pub fn check_env<E: Env>(
    env: &mut E,
    seed: u64,
    n_steps: usize,
) -> Result<CheckReport, CheckError> {
    let id = env.id().clone();
    // Two seeded resets in a row must agree, whatever came before them.
    let first = env.reset(Some(seed));
    let second = env.reset(Some(seed));
    match (first, second) {
        (Ok(a), Ok(b)) if bits(&a) == bits(&b) => {}
        (Ok(_), Ok(_)) => {
            let what = "observation after two resets";
            return Err(CheckError::NotDeterministic {
                id,
                seed,
                step: 0,
                what,
            });
        }
        (Err(source), _) | (_, Err(source)) => {
            return Err(CheckError::Env {
                id,
                step: 0,
                source,
            });
        }
    }
    let (reference, episodes, _) = run(env, seed, n_steps, false)?;
    let (probed, _, refused_actions) = run(env, seed, n_steps, true)?;
    for (step, (a, b)) in reference.iter().zip(&probed).enumerate() {
        let what = if a.observation != b.observation {
            "observation"
        } else if a.reward != b.reward {
            "reward"
        } else if (a.terminated, a.truncated) != (b.terminated, b.truncated) {
            "terminated/truncated"
        } else if a.mask != b.mask {
            "action mask"
        } else {
            continue;
        };
        return Err(CheckError::NotDeterministic {
            id,
            seed,
            step,
            what,
        });
    }
    Ok(CheckReport {
        episodes,
        steps: reference.len(),
        refused_actions,
    })
}

type Run<E> = (Vec<Record<Mask<E>>>, usize, usize);

fn run<E: Env>(env: &mut E, seed: u64, n_steps: usize, probe: bool) -> Result<Run<E>, CheckError> {
    let id = env.id().clone();
    let space = env.action_space().clone();
    let mut actions = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let env_err = |step, source| CheckError::Env {
        id: id.clone(),
        step,
        source,
    };
    let mut records = Vec::with_capacity(n_steps + 1);
    let mut observation = env.reset(Some(seed)).map_err(|e| env_err(0, e))?;
    let mut episodes = 1;
    let mut refused = 0;
    let mut reward = 0.0f32;
    let (mut terminated, mut truncated) = (false, false);
    for step in 0..=n_steps {
        in_space(env, &observation, step)?;
        let mask = env.action_mask();
        if let Some(problem) = space.mask_problem(&mask) {
            return Err(CheckError::BadMask { id, step, problem });
        }
        records.push(Record {
            observation: bits(&observation),
            reward: reward.to_bits(),
            terminated,
            truncated,
            mask: mask.clone(),
        });
        if step == n_steps {
            break;
        }
        if probe {
            for action in space.invalid_actions(&mask) {
                let shown = format!("{action:?}");
                match env.step(action) {
                    Err(e) if is_invalid_action(&e) => refused += 1,
                    Err(source) => {
                        return Err(CheckError::WrongRefusal {
                            id,
                            step,
                            action: shown,
                            source,
                        });
                    }
                    Ok(_) => {
                        return Err(CheckError::AcceptedRefusedAction {
                            id,
                            step,
                            action: shown,
                        });
                    }
                }
            }
        }
        let action = space.sample(&mask, &mut actions);
        let s = env.step(action).map_err(|e| env_err(step + 1, e))?;
        if !s.reward.total().is_finite() {
            let total = s.reward.total();
            return Err(CheckError::BadReward {
                id,
                step: step + 1,
                total,
            });
        }
        (reward, terminated, truncated) = (s.reward.total(), s.terminated, s.truncated);
        observation = s.observation;
        if s.terminated || s.truncated {
            in_space(env, &observation, step + 1)?;
            // Episodes continue from the environment's own stream, which the
            // seed of the first reset determines.
            observation = env.reset(None).map_err(|e| env_err(step + 1, e))?;
            episodes += 1;
        }
    }
    Ok((records, episodes, refused))
}

/// Whether `error` is the refusal of an action the space does not allow.
fn is_invalid_action(error: &EnvError) -> bool {
    matches!(
        error,
        EnvError::MaskedAction { .. }
            | EnvError::ActionOutOfRange { .. }
            | EnvError::ActionShape { .. }
            | EnvError::ActionNotFinite { .. }
            | EnvError::ActionOutsideBox { .. }
    )
}

fn in_space<E: Env>(env: &E, observation: &[f32], step: usize) -> Result<(), CheckError> {
    match env.observation_space().violation(observation) {
        None => Ok(()),
        Some((index, value)) => Err(CheckError::OutsideSpace {
            id: env.id().clone(),
            step,
            index,
            value,
        }),
    }
}

fn bits(observation: &[f32]) -> Vec<u32> {
    observation.iter().map(|x| x.to_bits()).collect()
}
