//! The physics of an episode: the world, rebuilt when an episode randomises what
//! is compiled into its model (servo stiffness, ground friction), and the start
//! state it begins from, made once per world and put back bit for bit.

use gait_robot::RobotModel;
use gait_sim::{Frozen, SimConfig, SimError, World};
use rand::Rng;

use super::JointWalkConfig;
use super::legs::LegLayout;

/// What an episode's draws chose, for the step's info.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeDraws {
    /// The servos' stiffness scale of the episode's world.
    pub stiffness_scale: f64,
    /// The ground friction set by the randomisation, if any.
    pub friction: Option<f64>,
    /// Control steps a target waits before it reaches the servos.
    pub latency_steps: usize,
}

/// A world and the start state of its episodes.
pub struct EpisodeWorld {
    world: World,
    /// The default posture reached from StandInit and held ([`make_start`]).
    start: Frozen,
    /// The physics settings the environment was built with, before any draw.
    base: SimConfig,
}

/// Brings `world` from its settled StandInit to the default posture over
/// `start_ramp_s`, holds it for `start_hold_s`, and copies that state whole.
fn make_start(
    world: &mut World,
    legs: &LegLayout,
    config: &JointWalkConfig,
) -> Result<Frozen, SimError> {
    world.reset();
    world.ramp_targets(legs.default_posture(), config.start_ramp_s)?;
    world.run_for(config.start_hold_s)?;
    Ok(world.freeze())
}

impl EpisodeWorld {
    /// Builds the world of `robot` with `sim` and its start state.
    pub fn new(
        robot: &RobotModel,
        sim: SimConfig,
        legs: &LegLayout,
        config: &JointWalkConfig,
    ) -> Result<Self, SimError> {
        let mut world = World::new(robot, sim.clone())?;
        let start = make_start(&mut world, legs, config)?;
        Ok(EpisodeWorld {
            world,
            start,
            base: sim,
        })
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, to step.
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// Puts the world at the start of an episode seeded by `seed`: the draws of
    /// `config.randomise` (each from a stream of its own, derived from `seed`), the
    /// world rebuilt if they change its model, the start state thawed, the sensor
    /// noise reseeded, and the start posture perturbed if asked.
    pub fn begin(
        &mut self,
        seed: u64,
        legs: &LegLayout,
        config: &JointWalkConfig,
    ) -> Result<EpisodeDraws, SimError> {
        let r = &config.randomise;
        if r.rebuilds_world() {
            let mut sim = self.base.clone();
            if r.stiffness_spread_pct > 0.0 {
                let p = r.stiffness_spread_pct / 100.0;
                let draw = gait_env::derive_rng(seed, "episode stiffness").random_range(-p..=p);
                sim.servo_stiffness_scale = self.base.servo_stiffness_scale * (1.0 + draw);
            }
            if let Some([low, high]) = r.friction_range {
                let mut rng = gait_env::derive_rng(seed, "episode friction");
                sim.terrain.friction = Some(rng.random_range(low..=high));
            }
            if &sim != self.world.config() {
                // Stiffness and friction are compiled into the model: a world of
                // its own, and a start state of its own.
                let robot = self.world.robot().clone();
                self.world = World::new(&robot, sim)?;
                self.start = make_start(&mut self.world, legs, config)?;
            }
        }
        self.world.thaw(&self.start);
        self.world.reseed_noise(seed);
        if r.start_perturbation_deg > 0.0 {
            let stream = gait_env::derive_seed(seed, "start perturbation");
            let (posture, deg) = (legs.default_posture(), r.start_perturbation_deg);
            self.world
                .hold_perturbed(posture, deg, stream, crate::START_SETTLE_S)?;
        }
        let max = r.max_action_latency_steps as usize;
        let latency_steps = if max > 0 {
            gait_env::derive_rng(seed, "episode latency").random_range(0..=max)
        } else {
            0
        };
        Ok(EpisodeDraws {
            stiffness_scale: self.world.config().servo_stiffness_scale,
            friction: r.friction_range.and(self.world.config().terrain.friction),
            latency_steps,
        })
    }
}
