//! # gait-env: the environment contract
//!
//! Every environment of gaitlab (the classic sanity task here, the pose and walk
//! levels built on the physics crates elsewhere) implements one trait, [`Env`],
//! after Gymnasium's `core.py`:
//!
//! * [`Env::reset`] takes an optional seed and returns the first observation;
//! * [`Env::step`] takes an action of the environment's space and returns a [`Step`]: the
//!   observation, the reward as named terms ([`Reward`]) and their sum,
//!   `terminated` (the task ended: goal reached, fall) and `truncated` (a limit
//!   outside the task ended the episode: time) as two separate flags, and a typed
//!   info value;
//! * the action space is named by type ([`Env::Space`], an [`ActionSpace`]):
//!   [`Discrete`], with an [`ActionMask`] of the actions allowed in the current
//!   state (for example joint modules at a joint limit), or a [`BoxSpace`] of
//!   reals (joint targets), whose actions are refused when they hold a NaN or
//!   leave the box.
//!
//! Errors are values: a step that cannot be computed (a diverging simulation, a
//! masked or out-of-range action) is an [`EnvError`], never a NaN observation.
//! The time limit is a wrapper ([`TimeLimit`]), not part of any task, and
//! [`check_env`] verifies the contract (seeded determinism, observations inside
//! their space, no NaN, invalid actions refused) for every environment.
//!
//! Two classic tasks give the learners known scores: CartPole-v1 (discrete)
//! and Pendulum-v1 (a box), both with Gymnasium's dynamics.
//!
//! Environment ids are versioned ([`EnvId`], e.g. `CartPole-v1`): a change of
//! reward, observation or termination bumps the version.
//!
//! This crate has no physics dependency on purpose: the learning crate depends
//! on the contract only, and the physics levels implement it in their own crate.

mod action;
mod check;
pub mod classic;
mod env;
mod error;
mod id;
mod reward;
mod seed;
mod space;
mod time_limit;

pub use action::{ActionSpace, Discrete, NoMask, SpaceSpec};
pub use check::{CheckError, CheckReport, check_env};
pub use env::{Action, Env, Mask, Step};
pub use error::EnvError;
pub use id::EnvId;
pub use reward::{Reward, RewardTerm};
pub use seed::{derive_rng, derive_seed, derive_seed_indexed};
pub use space::{ActionMask, BoxSpace};
pub use time_limit::{TimeLimit, TimeLimitInfo};
