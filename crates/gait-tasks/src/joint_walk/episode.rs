//! The physics of an episode: the world, rebuilt when an episode randomises what
//! is compiled into its model (servo stiffness and damping, ground friction, link
//! masses, joint armature and friction, the physics step), and the start state it
//! begins from, made once per world and put back bit for bit.

use gait_robot::RobotModel;
use gait_sim::{Frozen, Push, SimConfig, SimError, World};
use rand::Rng;

use super::legs::LegLayout;
use super::{JointWalkConfig, JointWalkRandomisation, PUSH_DURATION_S};

/// What an episode's draws chose, for the step's info.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeDraws {
    /// The servos' stiffness scale of the episode's world.
    pub stiffness_scale: f64,
    /// The ground friction set by the randomisation, if any.
    pub friction: Option<f64>,
    /// Control steps a target waits before it reaches the servos.
    pub latency_steps: usize,
    /// The servos' damping scale of the episode's world.
    pub damping_scale: f64,
    /// The episode's world's scale on every link's mass and inertia.
    pub link_mass_scale: f64,
    /// The episode's world's scale on the torso's own mass and inertia, on top.
    pub torso_mass_scale: f64,
    /// Armature added to every joint's in the episode's world, kg·m².
    pub armature_add: f64,
    /// Every joint's dry friction in the episode's world, N·m; none: the file's.
    pub friction_loss: Option<f64>,
    /// The episode's physics step, seconds.
    pub timestep_s: f64,
    /// Physics steps of one control step at that physics step.
    pub physics_steps_per_control: usize,
    /// Control steps the inertial unit's readings are late.
    pub imu_latency_steps: usize,
}

impl EpisodeDraws {
    /// What the episodes of `world` draw, with `latency_steps`; the friction shown
    /// only if `r` draws it.
    pub(crate) fn of(
        world: &World,
        r: &JointWalkRandomisation,
        [latency_steps, imu_latency_steps]: [usize; 2],
        config: &JointWalkConfig,
    ) -> Result<Self, SimError> {
        let sim = world.config();
        Ok(EpisodeDraws {
            stiffness_scale: sim.servo_stiffness_scale,
            friction: r.friction_range.and(sim.terrain.friction),
            latency_steps,
            damping_scale: sim.servo_damping_scale,
            link_mass_scale: sim.link_mass_scale,
            torso_mass_scale: sim.torso_mass_scale,
            armature_add: sim.joint_armature_add,
            friction_loss: sim.joint_friction_loss,
            timestep_s: sim.timestep_s,
            physics_steps_per_control: sim
                .steps_per(config.control_dt_s, "joint_walk.control_dt_s")?,
            imu_latency_steps,
        })
    }
}

/// `base` times one plus a uniform draw within ± `pct` percent from `stream` of
/// `seed`; `base` itself when `pct` is 0.
fn spread(base: f64, pct: f64, seed: u64, stream: &str) -> f64 {
    if pct > 0.0 {
        let p = pct / 100.0;
        base * (1.0 + gait_env::derive_rng(seed, stream).random_range(-p..=p))
    } else {
        base
    }
}

/// A uniform draw in `[low, high]` from `stream` of `seed`.
fn draw_in([low, high]: [f64; 2], seed: u64, stream: &str) -> f64 {
    gait_env::derive_rng(seed, stream).random_range(low..=high)
}

impl JointWalkRandomisation {
    /// The physics settings the episode seeded by `seed` walks in: `base` with each
    /// of the draws, from a stream of its own, and its terrain if `terrains` is set.
    pub fn drawn_sim(&self, base: &SimConfig, seed: u64) -> SimConfig {
        let mut sim = base.clone();
        if !self.terrains.is_empty() {
            let k =
                gait_env::derive_rng(seed, "episode terrain").random_range(0..self.terrains.len());
            sim.terrain = self.terrains[k].with_bump_seed(gait_env::derive_seed(seed, "bumps"));
        }
        self.drawn_physics(&sim, seed)
    }

    /// `base` with the draws of the episode seeded by `seed` that are compiled into
    /// the model (servos, masses, ground friction, joints, the physics step, the
    /// contacts), each from a stream of its own (a drawn friction overrides the
    /// terrain's); the terrain's shape, the pushes and the latencies aside. `eval
    /// --randomise` draws a trial's physics so.
    pub fn drawn_physics(&self, base: &SimConfig, seed: u64) -> SimConfig {
        let mut sim = base.clone();
        // The stream labels of the first randomisations are kept, so that their draws
        // for a seed are what they were before the others existed.
        sim.servo_stiffness_scale = spread(
            base.servo_stiffness_scale,
            self.stiffness_spread_pct,
            seed,
            "episode stiffness",
        );
        if let Some(range) = self.friction_range {
            sim.terrain.friction = Some(draw_in(range, seed, "episode friction"));
        }
        sim.servo_damping_scale = spread(
            base.servo_damping_scale,
            self.damping_spread_pct,
            seed,
            "episode damping",
        );
        sim.link_mass_scale = spread(
            base.link_mass_scale,
            self.link_mass_spread_pct,
            seed,
            "episode link mass",
        );
        sim.torso_mass_scale = spread(
            base.torso_mass_scale,
            self.torso_mass_spread_pct,
            seed,
            "episode torso mass",
        );
        if let Some(range) = self.armature_add_range {
            sim.joint_armature_add =
                base.joint_armature_add + draw_in(range, seed, "episode armature");
        }
        if let Some(range) = self.friction_loss_range {
            sim.joint_friction_loss = Some(draw_in(range, seed, "episode joint friction"));
        }
        if !self.timestep_choices_s.is_empty() {
            let mut rng = gait_env::derive_rng(seed, "episode timestep");
            sim.timestep_s =
                self.timestep_choices_s[rng.random_range(0..self.timestep_choices_s.len())];
        }
        if let Some(range) = self.contact_timeconst_range_s {
            sim.contact_timeconst_s = Some(draw_in(range, seed, "episode contact softness"));
        }
        if !self.friction_cones.is_empty() {
            let k = gait_env::derive_rng(seed, "episode friction cone")
                .random_range(0..self.friction_cones.len());
            sim.friction_cone = Some(self.friction_cones[k]);
        }
        sim
    }
}

/// The draw in `0..=max` from `stream` of `seed`; 0 without drawing when `max` is 0.
fn draw_steps(max: u32, seed: u64, stream: &str) -> usize {
    if max > 0 {
        gait_env::derive_rng(seed, stream).random_range(0..=max as usize)
    } else {
        0
    }
}

/// The pushes of an episode: the `k`-th from the stream `derive_seed_indexed(seed,
/// "push", k)`, so that they are a function of the reset seed alone.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pushes {
    seed: u64,
    drawn: u64,
    /// World time of the next push, seconds; none without pushes.
    next_s: Option<f64>,
}

impl Pushes {
    /// No pushes.
    pub(crate) fn none() -> Self {
        Pushes {
            seed: 0,
            drawn: 0,
            next_s: None,
        }
    }

    /// The pushes of the episode seeded by `seed` that starts at world time
    /// `now_s`: the first one interval after it.
    pub(crate) fn new(r: &JointWalkRandomisation, seed: u64, now_s: f64) -> Self {
        let seed = gait_env::derive_seed(seed, "pushes");
        let mut pushes = Pushes {
            seed,
            drawn: 0,
            next_s: None,
        };
        if r.push_impulse_range_n_s.is_some() {
            let first = draw_in(r.push_interval_s, seed, "first push");
            pushes.next_s = Some(now_s + first);
        }
        pushes
    }

    /// Schedules the push that is due by `world`'s time, if any, and draws when the
    /// next comes.
    pub(crate) fn apply_due(
        &mut self,
        world: &mut World,
        r: &JointWalkRandomisation,
    ) -> Result<(), SimError> {
        let (Some(next), Some(impulse)) = (self.next_s, r.push_impulse_range_n_s) else {
            return Ok(());
        };
        let now = world.time();
        if now + 1e-9 < next {
            return Ok(());
        }
        let stream = gait_env::derive_seed_indexed(self.seed, "push", self.drawn);
        self.drawn += 1;
        let mut rng = gait_env::derive_rng(stream, "push");
        let size = rng.random_range(impulse[0]..=impulse[1]);
        let angle = rng.random_range(0.0..std::f64::consts::TAU);
        world.schedule_push(Push {
            start_s: now,
            duration_s: PUSH_DURATION_S,
            impulse_n_s: [size * angle.cos(), size * angle.sin(), 0.0],
        })?;
        let [low, high] = r.push_interval_s;
        self.next_s = Some(next + rng.random_range(low..=high));
        Ok(())
    }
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
            let sim = r.drawn_sim(&self.base, seed);
            if &sim != self.world.config() {
                // These settings are compiled into the model: a world of its own,
                // and a start state of its own.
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
        let latency = [
            draw_steps(r.max_action_latency_steps, seed, "episode latency"),
            draw_steps(r.max_imu_latency_steps, seed, "episode imu latency"),
        ];
        EpisodeDraws::of(&self.world, r, latency, config)
    }
}
