//! PPO behind the [`Learner`] contract: [`Ppo`] steps its environments on
//! rayon's threads (each environment's step depends only on its own state and
//! seeds, so the result does not depend on the threads' schedule).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use gait_env::{BoxSpace, Env};

use super::Ppo;
use super::collect::step_in_parallel;
use crate::LearnError;
use crate::learner::{Learner, Policy, Trained};

impl<E: Env<Space = BoxSpace> + Send> Learner<E> for Ppo {
    fn steps(&self) -> u64 {
        self.steps
    }

    fn parallel_envs(&self) -> usize {
        self.config.num_envs
    }

    fn train_until(
        &mut self,
        envs: &mut [E],
        until_step: u64,
        run_dir: &Path,
        stop: Option<&AtomicBool>,
    ) -> Result<Trained, LearnError> {
        self.train(envs, until_step, run_dir, stop, step_in_parallel::<E>)
    }

    fn greedy_policy(&self) -> Box<dyn Policy<BoxSpace>> {
        Box::new(self.policy())
    }

    fn config_toml(&self) -> String {
        self.config_table()
    }
}
