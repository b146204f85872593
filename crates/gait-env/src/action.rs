//! Action spaces: discrete (`Discrete`, with an [`ActionMask`]) or a box of
//! reals ([`BoxSpace`]), after Gymnasium's `spaces.Discrete` and `spaces.Box`.
//!
//! An environment names its action space by type ([`crate::Env::Space`]); the
//! space says what one action is, what the mask of the current state is (an
//! [`ActionMask`] for a discrete space, [`NoMask`] for a box), how a valid
//! action is drawn at random, and which actions must be refused. A generic
//! learner or checker works through this trait and never matches on a kind.

use rand::{Rng, RngCore};

use crate::{ActionMask, BoxSpace, EnvError};

/// What a learner, a checker or a binding needs to know of an action space.
pub trait ActionSpace: Clone + std::fmt::Debug + Send + Sync + 'static {
    /// One action: an index for a discrete space, one value per component
    /// for a box.
    type Action: Clone + std::fmt::Debug + PartialEq + Send + Sync;
    /// The actions allowed in a state: an [`ActionMask`] for a discrete
    /// space; [`NoMask`] for a box, whose actions are all allowed.
    type Mask: Clone + std::fmt::Debug + PartialEq + Send + Sync;

    /// The space as plain data, for bindings, exports and run records.
    fn spec(&self) -> SpaceSpec;
    /// The mask that allows every action of the space.
    fn full_mask(&self) -> Self::Mask;
    /// `Ok` when `action` belongs to the space and `mask` allows it; else the
    /// error an environment returns for it (the state left unchanged).
    fn validate(&self, action: &Self::Action, mask: &Self::Mask) -> Result<(), EnvError>;
    /// Why `mask` is not a mask of this space (wrong length, nothing allowed).
    fn mask_problem(&self, mask: &Self::Mask) -> Option<String>;
    /// A valid action drawn uniformly (among the allowed ones, for a mask).
    fn sample(&self, mask: &Self::Mask, rng: &mut dyn RngCore) -> Self::Action;
    /// Actions an environment must refuse in a state with `mask`: the masked
    /// and an out-of-range index; for a box, a wrong length, a NaN, and a value
    /// past each finite bound.
    fn invalid_actions(&self, mask: &Self::Mask) -> Vec<Self::Action>;
}

/// The mask of a box space: every action inside the box is allowed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoMask;

/// A discrete space of `n` actions, `0..n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Discrete {
    n: usize,
}

impl Discrete {
    /// The space of `n` actions; panics on `n = 0`, which is a programming
    /// error in an environment's constructor.
    pub const fn new(n: usize) -> Self {
        assert!(n > 0, "a discrete space with no action");
        Self { n }
    }

    /// The number of actions.
    pub const fn n(&self) -> usize {
        self.n
    }
}

/// An action space as plain data (what Gymnasium's `Discrete(n)` or
/// `Box(low, high)` would be built from).
#[derive(Debug, Clone, PartialEq)]
pub enum SpaceSpec {
    /// `n` actions, `0..n`.
    Discrete {
        /// The number of actions.
        n: usize,
    },
    /// One real per component, each within its bounds.
    Box {
        /// Lower bounds (the action's units).
        low: Vec<f32>,
        /// Upper bounds (the action's units).
        high: Vec<f32>,
    },
}

impl ActionSpace for Discrete {
    type Action = usize;
    type Mask = ActionMask;

    fn spec(&self) -> SpaceSpec {
        SpaceSpec::Discrete { n: self.n }
    }

    fn full_mask(&self) -> ActionMask {
        ActionMask::all(self.n)
    }

    fn validate(&self, &action: &usize, mask: &ActionMask) -> Result<(), EnvError> {
        if action >= self.n {
            return Err(EnvError::ActionOutOfRange {
                action,
                n_actions: self.n,
            });
        }
        if !mask.is_allowed(action) {
            return Err(EnvError::MaskedAction { action });
        }
        Ok(())
    }

    fn mask_problem(&self, mask: &ActionMask) -> Option<String> {
        let allowed = mask.count_allowed();
        (mask.len() != self.n || allowed == 0).then(|| {
            format!(
                "{} flags for {} actions, {allowed} allowed",
                mask.len(),
                self.n
            )
        })
    }

    fn sample(&self, mask: &ActionMask, rng: &mut dyn RngCore) -> usize {
        let allowed: Vec<usize> = mask.allowed().collect();
        allowed[rng.random_range(0..allowed.len())]
    }

    fn invalid_actions(&self, mask: &ActionMask) -> Vec<usize> {
        (0..self.n)
            .filter(|&a| !mask.is_allowed(a))
            .chain([self.n])
            .collect()
    }
}

impl BoxSpace {
    /// `Ok` when `action` has the box's length and every component is finite
    /// and within its bounds; else the error naming the first that is not.
    ///
    /// ```
    /// use gait_env::{BoxSpace, EnvError};
    /// let space = BoxSpace::new(vec![-2.0], vec![2.0]);
    /// assert_eq!(space.check_action(&[1.5]), Ok(()));
    /// assert!(matches!(space.check_action(&[2.5]), Err(EnvError::ActionOutsideBox { index: 0, .. })));
    /// assert!(matches!(space.check_action(&[f32::NAN]), Err(EnvError::ActionNotFinite { .. })));
    /// assert!(matches!(space.check_action(&[0.0, 0.0]), Err(EnvError::ActionShape { len: 2, dim: 1 })));
    /// ```
    pub fn check_action(&self, action: &[f32]) -> Result<(), EnvError> {
        if action.len() != self.dim() {
            return Err(EnvError::ActionShape {
                len: action.len(),
                dim: self.dim(),
            });
        }
        for (index, (&value, (&low, &high))) in action
            .iter()
            .zip(self.low.iter().zip(&self.high))
            .enumerate()
        {
            if !value.is_finite() {
                return Err(EnvError::ActionNotFinite { index, value });
            }
            if value < low || value > high {
                return Err(EnvError::ActionOutsideBox {
                    index,
                    value,
                    low,
                    high,
                });
            }
        }
        Ok(())
    }

    /// `action` with each component clipped into its bounds (a NaN becomes
    /// the middle of a finite interval, else 0), as Gymnasium's `ClipAction`.
    pub fn clip(&self, action: &[f32]) -> Vec<f32> {
        action
            .iter()
            .zip(self.low.iter().zip(&self.high))
            .map(|(&a, (&l, &h))| {
                if a.is_nan() {
                    if l.is_finite() && h.is_finite() {
                        0.5 * (l + h)
                    } else {
                        0.0f32.clamp(l, h)
                    }
                } else {
                    a.clamp(l, h)
                }
            })
            .collect()
    }
}

impl ActionSpace for BoxSpace {
    type Action = Vec<f32>;
    type Mask = NoMask;

    fn spec(&self) -> SpaceSpec {
        SpaceSpec::Box {
            low: self.low.clone(),
            high: self.high.clone(),
        }
    }

    fn full_mask(&self) -> NoMask {
        NoMask
    }

    fn validate(&self, action: &Vec<f32>, _: &NoMask) -> Result<(), EnvError> {
        self.check_action(action)
    }

    fn mask_problem(&self, _: &NoMask) -> Option<String> {
        None
    }

    /// Uniform within finite bounds; a standard normal draw (clipped to the
    /// finite side) where a bound is infinite, as Gymnasium's `Box.sample`.
    fn sample(&self, _: &NoMask, rng: &mut dyn RngCore) -> Vec<f32> {
        self.low
            .iter()
            .zip(&self.high)
            .map(|(&l, &h)| match (l.is_finite(), h.is_finite()) {
                (true, true) => l + (h - l) * rng.random::<f32>(),
                _ => {
                    // Box-Muller: one standard normal from two uniforms.
                    let u1: f32 = rng.random::<f32>().max(f32::MIN_POSITIVE);
                    let u2: f32 = rng.random();
                    let z = (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos();
                    z.clamp(l, h)
                }
            })
            .collect()
    }

    fn invalid_actions(&self, _: &NoMask) -> Vec<Vec<f32>> {
        let middle = self.clip(&vec![f32::NAN; self.dim()]);
        let mut invalid = vec![vec![0.0; self.dim() + 1]];
        for i in 0..self.dim() {
            let mut nan = middle.clone();
            nan[i] = f32::NAN;
            invalid.push(nan);
            for past in [self.low[i] - 1.0, self.high[i] + 1.0] {
                if past.is_finite() && (past < self.low[i] || past > self.high[i]) {
                    let mut outside = middle.clone();
                    outside[i] = past;
                    invalid.push(outside);
                }
            }
        }
        invalid
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;

    #[test]
    fn box_samples_stay_inside_and_invalid_actions_are_refused() {
        let space = BoxSpace::new(
            vec![-1.0, 0.0, -f32::INFINITY],
            vec![1.0, 3.0, f32::INFINITY],
        );
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..1000 {
            let a = space.sample(&NoMask, &mut rng);
            assert_eq!(space.validate(&a, &NoMask), Ok(()), "{a:?}");
        }
        let invalid = space.invalid_actions(&NoMask);
        // A wrong length, three NaNs and the four finite bounds passed.
        assert_eq!(invalid.len(), 1 + 3 + 4);
        for a in invalid {
            assert!(space.validate(&a, &NoMask).is_err(), "{a:?} accepted");
        }
    }

    #[test]
    fn discrete_samples_only_allowed_actions() {
        let space = Discrete::new(4);
        let mask = ActionMask::from_allowed(vec![false, true, false, true]);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..100 {
            assert!(mask.is_allowed(space.sample(&mask, &mut rng)));
        }
        assert_eq!(space.invalid_actions(&mask), vec![0, 2, 4]);
        assert!(space.mask_problem(&ActionMask::all(3)).is_some());
        assert!(
            space
                .mask_problem(&ActionMask::from_allowed(vec![false; 4]))
                .is_some()
        );
        assert_eq!(space.mask_problem(&mask), None);
    }

    #[test]
    fn clipping_brings_any_action_inside() {
        let space = BoxSpace::new(vec![-2.0, -1.0], vec![2.0, 1.0]);
        assert_eq!(space.clip(&[3.0, f32::NAN]), vec![2.0, 0.0]);
        assert_eq!(space.clip(&[-7.0, 0.5]), vec![-2.0, 0.5]);
    }
}
