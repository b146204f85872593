//! The world: one robot, its terrain and a wall, stepped by MuJoCo.

use std::sync::Arc;

use std::sync::atomic::{AtomicU64, Ordering};

use gait_robot::{JointId, Joints, RobotModel};
use mujoco_rs::mujoco_c::{mjtState, mjtWarning};
use mujoco_rs::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::{Ground, SimConfig, SimError};

/// Everything needed to put the world back exactly where it was: the engine's full
/// integration state (positions, velocities, servo filter states, controls, warm
/// start, time) and the sensor-noise stream.
#[derive(Clone, Debug)]
pub struct Snapshot {
    state: Box<[f64]>,
    noise_rng: ChaCha8Rng,
    ramp: Option<Ramp>,
}

/// A world's whole engine data at one instant, copied with MuJoCo's `mj_copyData`
/// ([`World::freeze`]). A [`Snapshot`] keeps the integration state and recomputes the
/// rest on restoring, so what the sensors read right after differs from what they
/// read after the step that reached it; this keeps everything (contacts, forces,
/// sensor data of the last step), so that going on from [`World::thaw`] is going on
/// from where it was taken, bit for bit. It is a copy of the engine's whole data,
/// its memory arena included, not a vector of a few hundred numbers: for the few
/// states a run returns to again and again.
pub struct Frozen {
    data: MjData<Arc<MjModel>>,
    noise_rng: ChaCha8Rng,
    push: Option<Scheduled>,
    push_ending: bool,
    ramp: Option<Ramp>,
}

impl std::fmt::Debug for Frozen {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Frozen")
            .field("time_s", &self.data.time())
            .finish_non_exhaustive()
    }
}

/// Physics steps taken by every world of this process (one relaxed atomic add per
/// `step_n` call, not per step: free beside a MuJoCo step).
static PHYSICS_STEPS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    /// Physics steps taken by the worlds of this thread.
    static THREAD_PHYSICS_STEPS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Standard gravity, m/s²: MuJoCo's default, which the robot models keep.
pub const STANDARD_GRAVITY_M_S2: f64 = 9.81;

/// Physics steps taken so far by every [`World`] of this process: what a run's
/// simulation cost is measured in (greedy checks, holds and verification included).
pub fn physics_steps() -> u64 {
    PHYSICS_STEPS.load(Ordering::Relaxed)
}

/// Physics steps taken so far by the worlds of the calling thread: the cost of one
/// part of a run when runs share the process (each pose run keeps to one thread).
pub fn thread_physics_steps() -> u64 {
    THREAD_PHYSICS_STEPS.with(std::cell::Cell::get)
}

/// Engine indices looked up by name once, when the world is built.
#[derive(Debug, Clone)]
pub(crate) struct Indices {
    pub qpos: Joints<usize>,
    pub actuator: Joints<Option<usize>>,
    pub free_qpos: usize,
    pub free_dof: usize,
    pub torso_body: usize,
    pub foot_body: [usize; 2],
    /// The hands' bodies, if the robot names them.
    pub hand_body: Option<[usize; 2]>,
    /// Each foot's sole geoms (one or more boxes).
    pub sole_geom: [Vec<usize>; 2],
    pub sonar_site: [usize; 2],
    pub imu_site: usize,
    pub gyro_adr: usize,
    pub accel_adr: usize,
    pub wall_mocap: usize,
    pub wall_half_thickness: f64,
}

/// A simulated robot standing on a floor in front of a wall.
///
/// Built once (loading and settling take milliseconds), then [`World::reset`] puts it
/// back in the saved standing state in microseconds.
pub struct World {
    pub(crate) data: MjData<Arc<MjModel>>,
    pub(crate) robot: RobotModel,
    pub(crate) config: SimConfig,
    pub(crate) idx: Indices,
    pub(crate) noise_rng: ChaCha8Rng,
    /// Scratch data for forward kinematics from the robot's own readings
    /// ([`World::sonar_lead_over_feet_m`]); never stepped.
    pub(crate) kin: MjData<Arc<MjModel>>,
    standing: Snapshot,
    /// Positive mechanical work of the actuators since the world was built, joules.
    work_j: f64,
    /// The terrain made concrete: its height under any point.
    pub(crate) ground: Ground,
    /// The push under way or to come, if any.
    push: Option<Scheduled>,
    /// A push's last step was taken: its force comes off before the next.
    push_ending: bool,
    /// The servo targets' move under way, if any ([`World::set_targets_ramped`]).
    ramp: Option<Ramp>,
}

/// Servo targets on their way from one set to another, a physics step's share at a
/// time ([`World::set_targets_ramped`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ramp {
    from: Joints<f64>,
    to: Joints<f64>,
    steps: usize,
    done: usize,
}

/// A push on the torso: an impulse spread evenly over a short interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// When it starts, seconds of the world's time (since the last reset).
    pub start_s: f64,
    /// How long it lasts, seconds (rounded to whole physics steps, at least one).
    pub duration_s: f64,
    /// The impulse, newton-seconds, in the world frame: the torso's momentum changes
    /// by this much (the force is the impulse over the duration).
    pub impulse_n_s: [f64; 3],
}

/// A push the world is applying: its force and the physics steps it has left.
#[derive(Debug, Clone, Copy)]
struct Scheduled {
    start_s: f64,
    steps_left: usize,
    force_n: [f64; 3],
}

const STATE_SPEC: u32 = mjtState::mjSTATE_INTEGRATION as u32;

fn lookup(
    model: &MjModel,
    robot: &RobotModel,
    kind: &'static str,
    obj: MjtObjBase,
    name: &str,
) -> Result<usize, SimError> {
    model
        .name_to_id(obj, name)
        .ok_or_else(|| SimError::Missing {
            path: robot.mjcf_path.clone(),
            kind,
            name: name.to_owned(),
        })
}

fn indices(model: &MjModel, robot: &RobotModel) -> Result<Indices, SimError> {
    let find = |kind, obj, name: &str| lookup(model, robot, kind, obj, name);
    let joints = &robot.joints;
    let mut qpos = joints.splat(0);
    let mut actuator = joints.splat(None);
    for j in joints.ids() {
        let name = joints.name(j);
        let id = find("joint", MjtObjBase::mjOBJ_JOINT, name)?;
        qpos[j] = model.jnt_qposadr()[id] as usize;
        // A joint that follows another's motor (the NAO's RHipYawPitch) has none.
        actuator[j] = model.name_to_id(MjtObjBase::mjOBJ_ACTUATOR, name);
        if actuator[j].is_none() && joints.follows(j).is_none() {
            return Err(SimError::Missing {
                path: robot.mjcf_path.clone(),
                kind: "actuator",
                name: name.to_owned(),
            });
        }
    }
    let torso_body = find("body", MjtObjBase::mjOBJ_BODY, &robot.torso_body)?;
    let free = (0..model.ffi().njnt as usize)
        .find(|&i| model.jnt_bodyid()[i] as usize == torso_body)
        .ok_or_else(|| SimError::Missing {
            path: robot.mjcf_path.clone(),
            kind: "joint",
            name: "free joint of the torso".into(),
        })?;
    let wall_body = find("body", MjtObjBase::mjOBJ_BODY, "wall")?;
    let wall_geom = find("geom", MjtObjBase::mjOBJ_GEOM, "wall")?;
    let mocap = model.body_mocapid()[wall_body];
    if mocap < 0 {
        return Err(SimError::Missing {
            path: robot.mjcf_path.clone(),
            kind: "body",
            name: "wall (as a mocap body)".into(),
        });
    }
    let sole = |names: &[String]| -> Result<Vec<usize>, SimError> {
        names
            .iter()
            .map(|n| find("geom", MjtObjBase::mjOBJ_GEOM, n))
            .collect()
    };
    let gyro = find("sensor", MjtObjBase::mjOBJ_SENSOR, &robot.imu.gyro)?;
    let accel = find("sensor", MjtObjBase::mjOBJ_SENSOR, &robot.imu.accelerometer)?;
    Ok(Indices {
        qpos,
        actuator,
        free_qpos: model.jnt_qposadr()[free] as usize,
        free_dof: model.jnt_dofadr()[free] as usize,
        torso_body,
        foot_body: [
            find("body", MjtObjBase::mjOBJ_BODY, &robot.foot_bodies[0])?,
            find("body", MjtObjBase::mjOBJ_BODY, &robot.foot_bodies[1])?,
        ],
        hand_body: match &robot.hand_bodies {
            None => None,
            Some([l, r]) => Some([
                find("body", MjtObjBase::mjOBJ_BODY, l)?,
                find("body", MjtObjBase::mjOBJ_BODY, r)?,
            ]),
        },
        sole_geom: [sole(&robot.sole_geoms[0])?, sole(&robot.sole_geoms[1])?],
        sonar_site: [
            find("site", MjtObjBase::mjOBJ_SITE, &robot.sonar.sites[0])?,
            find("site", MjtObjBase::mjOBJ_SITE, &robot.sonar.sites[1])?,
        ],
        imu_site: find("site", MjtObjBase::mjOBJ_SITE, &robot.imu.site)?,
        gyro_adr: model.sensor_adr()[gyro] as usize,
        accel_adr: model.sensor_adr()[accel] as usize,
        wall_mocap: mocap as usize,
        wall_half_thickness: model.geom_size()[wall_geom][0],
    })
}

impl World {
    /// Loads the robot's MJCF into the engine, places the robot in `StandInit` with its
    /// soles on the floor and the wall `config.wall_distance_m` ahead, lets it settle
    /// for `config.settle_s`, and saves that state as the standing state (time 0).
    pub fn new(robot: &RobotModel, config: SimConfig) -> Result<World, SimError> {
        config.validate()?;
        let load = |e: &dyn std::fmt::Display| SimError::Load {
            path: robot.mjcf_path.clone(),
            message: e.to_string(),
        };
        let ground = Ground::new(&config.terrain);
        let gains_as_written =
            config.servo_stiffness_scale == 1.0 && config.servo_damping_scale == 1.0;
        let mut model = if gains_as_written && config.terrain.is_plain() {
            MjModel::from_xml(&robot.mjcf_path).map_err(|e| load(&e))?
        } else {
            // Through the model-editing API: every position actuator's kp (its gain and
            // the matching bias term) and kv (its velocity bias term) scaled, the
            // terrain added, then compiled.
            let mut spec = MjSpec::from_xml(&robot.mjcf_path).map_err(|e| load(&e))?;
            let (k, d) = (config.servo_stiffness_scale, config.servo_damping_scale);
            for actuator in spec.actuator_iter_mut() {
                actuator.gainprm_mut()[0] *= k;
                actuator.biasprm_mut()[1] *= k;
                actuator.biasprm_mut()[2] *= d;
            }
            ground
                .build(&config.terrain, &mut spec)
                .map_err(|e| load(&format!("terrain {}: {e}", config.terrain.name)))?;
            spec.compile().map_err(|e| load(&e))?
        };
        model.opt_mut().timestep = config.timestep_s;
        let idx = indices(&model, robot)?;
        crate::randomise::apply(&mut model, &config, robot, idx.torso_body)?;
        let model = Arc::new(model);
        let data = MjData::new(model.clone());
        let kin = MjData::new(model.clone());
        let noise_rng = ChaCha8Rng::seed_from_u64(config.seed);
        let placeholder = Snapshot {
            state: Box::new([]),
            noise_rng: noise_rng.clone(),
            ramp: None,
        };
        let mut world = World {
            data,
            robot: robot.clone(),
            config,
            idx,
            noise_rng,
            kin,
            standing: placeholder,
            work_j: 0.0,
            ground,
            push: None,
            push_ending: false,
            ramp: None,
        };
        world.place_standing()?;
        world.standing = world.snapshot();
        Ok(world)
    }

    fn place_standing(&mut self) -> Result<(), SimError> {
        let stand = self.robot.stand_init;
        let idx = self.idx.clone();
        {
            let qpos = self.data.qpos_mut();
            for (j, v) in stand.iter() {
                qpos[idx.qpos[j]] = v;
            }
            // Upright torso, origin above the world origin; height fixed below.
            qpos[idx.free_qpos..idx.free_qpos + 7]
                .copy_from_slice(&[0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0]);
        }
        self.set_targets_clamped(&stand);
        // Start the servo filters at the command, so that settling starts at rest.
        if self.data.model().ffi().na > 0 {
            let model = self.data.model().clone();
            let act_adr = model.actuator_actadr().to_vec();
            let ctrl = self.data.ctrl().to_vec();
            let act = self.data.act_mut();
            for (a, &adr) in act_adr.iter().enumerate() {
                if adr >= 0 {
                    act[adr as usize] = ctrl[a];
                }
            }
        }
        self.data.forward();
        // Lower the robot until its lowest sole corner touches the ground.
        let lowest = self.lowest_sole_z();
        self.data.qpos_mut()[idx.free_qpos + 2] -= lowest;
        self.place_wall(self.config.wall_distance_m);
        self.data.forward();
        let settle_steps = (self.config.settle_s / self.config.timestep_s).round() as usize;
        self.step_n(settle_steps)?;
        self.data.set_time(0.0);
        Ok(())
    }

    fn lowest_sole_z(&self) -> f64 {
        let mut lowest = f64::INFINITY;
        for &g in self.idx.sole_geom.iter().flatten() {
            let size = self.data.model().geom_size()[g];
            let pos = self.data.geom_xpos()[g];
            let mat = self.data.geom_xmat()[g];
            for corner in 0..8 {
                let s = |bit: usize| if corner & bit == 0 { -1.0 } else { 1.0 };
                let local = [s(1) * size[0], s(2) * size[1], s(4) * size[2]];
                let at = |row: usize| {
                    pos[row]
                        + mat[3 * row] * local[0]
                        + mat[3 * row + 1] * local[1]
                        + mat[3 * row + 2] * local[2]
                };
                lowest = lowest.min(at(2) - self.ground.height_at(at(0), at(1)));
            }
        }
        lowest
    }

    /// Moves the wall so that its face is `distance_m` ahead of the world origin (the
    /// robot's starting torso position), perpendicular to x, standing on the terrain.
    pub fn place_wall(&mut self, distance_m: f64) {
        let half = self.idx.wall_half_thickness;
        let m = self.idx.wall_mocap;
        let base = self.ground.height_at(distance_m, 0.0);
        self.data.mocap_pos_mut()[m] = [distance_m + half, 0.0, base + 0.3];
    }

    /// The terrain's height under the point `(x, y)` of the world, metres (0 on the
    /// start's floor): ground truth, for the fall rule, pictures and tests.
    pub fn terrain_height(&self, x: f64, y: f64) -> f64 {
        self.ground.height_at(x, y)
    }

    /// The terrain along the walking line from `from_m` to `to_m`, as `(x, z)` points
    /// joined by straight lines, metres: for pictures.
    pub fn terrain_profile(&self, from_m: f64, to_m: f64) -> Vec<[f64; 2]> {
        self.ground.profile(from_m, to_m)
    }

    /// Schedules `push` on the torso's centre of mass, in place of any push to come; a
    /// reset removes it. The force is the impulse over the push's whole physics steps,
    /// so the torso receives the impulse exactly.
    pub fn schedule_push(&mut self, push: Push) -> Result<(), SimError> {
        let dt = self.config.timestep_s;
        if !(push.start_s.is_finite() && push.start_s >= 0.0) {
            return Err(SimError::Config {
                field: "push.start_s",
                value: push.start_s.to_string(),
                reason: "must be a non-negative time".into(),
            });
        }
        if !(push.duration_s.is_finite() && push.duration_s > 0.0 && push.duration_s <= 5.0) {
            return Err(SimError::Config {
                field: "push.duration_s",
                value: push.duration_s.to_string(),
                reason: "must be in (0, 5] s".into(),
            });
        }
        if push.impulse_n_s.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Config {
                field: "push.impulse_n_s",
                value: format!("{:?}", push.impulse_n_s),
                reason: "must be finite".into(),
            });
        }
        let steps = self.config.steps_near(push.duration_s);
        let per_s = 1.0 / (steps as f64 * dt);
        self.push = Some(Scheduled {
            start_s: push.start_s,
            steps_left: steps,
            force_n: push.impulse_n_s.map(|j| j * per_s),
        });
        Ok(())
    }

    /// The robot description this world was built from.
    pub fn robot(&self) -> &RobotModel {
        &self.robot
    }

    /// The settings this world was built with.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Simulated time since the last reset, seconds.
    pub fn time(&self) -> f64 {
        self.data.time()
    }

    /// Puts the world back into the saved standing state (exact, microseconds), with
    /// no push to come.
    pub fn reset(&mut self) {
        let standing = self.standing.clone();
        self.push = None;
        self.push_ending = false;
        self.push_torso([0.0; 3]);
        self.restore(&standing);
    }

    /// Puts the world back into the standing state and reseeds the sensor noise.
    pub fn reset_with_seed(&mut self, seed: u64) {
        self.reset();
        self.reseed_noise(seed);
    }

    /// Reseeds the sensor noise (as [`World::reset_with_seed`] does), the state kept.
    pub fn reseed_noise(&mut self, seed: u64) {
        self.noise_rng = ChaCha8Rng::seed_from_u64(seed);
    }

    /// Holds StandInit plus a random offset of up to `max_deg` degrees on every joint
    /// but the hands for `settle_s` seconds, so that runs do not all start from the same
    /// posture. The offsets are drawn from a stream seeded by `seed`; give it a seed
    /// apart from the one of `reset_with_seed`, which drives the sensor noise.
    pub fn hold_perturbed_stand(
        &mut self,
        max_deg: f64,
        seed: u64,
        settle_s: f64,
    ) -> Result<(), SimError> {
        let stand = self.robot.stand_init;
        self.hold_perturbed(&stand, max_deg, seed, settle_s)
    }

    /// [`World::hold_perturbed_stand`] about `posture` (servo targets, radians)
    /// instead of StandInit.
    pub fn hold_perturbed(
        &mut self,
        posture: &Joints<f64>,
        max_deg: f64,
        seed: u64,
        settle_s: f64,
    ) -> Result<(), SimError> {
        use rand::Rng;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut targets = *posture;
        for j in targets.ids() {
            if !self.robot.joints.is_normalised(j) {
                targets[j] += rng.random_range(-max_deg..=max_deg).to_radians();
            }
        }
        self.set_targets_clamped(&targets);
        self.run_for(settle_s)
    }

    /// Saves the whole state.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.data.state(STATE_SPEC),
            noise_rng: self.noise_rng.clone(),
            ramp: self.ramp,
        }
    }

    /// Copies the whole engine data, the sensor-noise stream and any push under way
    /// ([`Frozen`]). The actuators' work counted so far ([`World::positive_work_j`])
    /// stays with the world: [`World::thaw`] leaves it as it is.
    pub fn freeze(&self) -> Frozen {
        Frozen {
            data: self.data.clone(),
            noise_rng: self.noise_rng.clone(),
            push: self.push,
            push_ending: self.push_ending,
            ramp: self.ramp,
        }
    }

    /// Puts back a state copied by [`World::freeze`] of this world (or of one built
    /// alike: the same robot and simulation settings), exactly.
    pub fn thaw(&mut self, frozen: &Frozen) {
        frozen
            .data
            .copy_to(&mut self.data)
            .expect("a frozen state of this world fits its model");
        self.noise_rng = frozen.noise_rng.clone();
        self.push = frozen.push;
        self.push_ending = frozen.push_ending;
        self.ramp = frozen.ramp;
    }

    /// Restores a state saved by [`World::snapshot`] of this world.
    pub fn restore(&mut self, snapshot: &Snapshot) {
        self.data
            .set_state(&snapshot.state, STATE_SPEC)
            .expect("a snapshot of this world has the right size");
        self.noise_rng = snapshot.noise_rng.clone();
        self.ramp = snapshot.ramp;
        // Recompute positions, contacts and sensors for the restored state.
        self.data.forward();
    }

    /// Sets the servo target of every joint, clamping each to its range, and ends
    /// any ramp under way ([`World::set_targets_ramped`]).
    /// A joint that follows another's motor (the NAO's `RHipYawPitch`) is ignored: its
    /// leader's target drives both (NAOqi gives the left
    /// priority too).
    pub fn set_targets_clamped(&mut self, targets: &Joints<f64>) {
        self.ramp = None;
        self.write_targets(targets);
    }

    /// Starts moving the servo targets from the current ones to `goal` linearly
    /// over `seconds` (whole physics steps, at least one), each clamped to its
    /// joint's range: every physics step from here, whichever call takes it, moves
    /// them its share, as NAOqi's angle interpolation moves a joint over a time
    /// instead of at once. Setting targets, a reset or another ramp ends it; a
    /// snapshot and a freeze keep it. Returns the physics steps it takes.
    ///
    /// (Compiled, not run: a doc test's binary does not find the MuJoCo library; the
    /// same runs in `tests/world.rs`.)
    ///
    /// ```no_run
    /// # let robot = gait_robot::RobotModel::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/nao/nao.toml")).unwrap();
    /// use gait_sim::{SimConfig, World};
    /// let mut world = World::new(&robot, SimConfig::default()).unwrap();
    /// let knee = robot.joint("LKneePitch").unwrap();
    /// let mut goal = robot.stand_init;
    /// goal[knee] += 0.2;
    /// let steps = world.set_targets_ramped(&goal, 0.1);
    /// assert_eq!(world.targets()[knee], robot.stand_init[knee], "not moved before a step");
    /// world.step_n(steps / 2).unwrap();
    /// assert!((world.targets()[knee] - robot.stand_init[knee] - 0.1).abs() < 1e-9);
    /// world.step_n(steps).unwrap();
    /// assert_eq!(world.targets()[knee], goal[knee], "there, and held");
    /// ```
    pub fn set_targets_ramped(&mut self, goal: &Joints<f64>, seconds: f64) -> usize {
        let steps = (seconds / self.config.timestep_s).round().max(1.0) as usize;
        self.ramp = Some(Ramp {
            from: self.targets(),
            to: *goal,
            steps,
            done: 0,
        });
        steps
    }

    /// Writes servo targets, each clamped to its range.
    fn write_targets(&mut self, targets: &Joints<f64>) {
        let range = self.robot.joint_range;
        let actuator = self.idx.actuator;
        let ctrl = self.data.ctrl_mut();
        for j in actuator.ids() {
            if let Some(a) = actuator[j] {
                let [lo, hi] = range[j];
                ctrl[a] = targets[j].clamp(lo, hi);
            }
        }
    }

    /// Moves the servo targets from the current ones to `goal` linearly over
    /// `seconds` (at least one physics step), each clamped to its joint's range, and
    /// runs those steps ([`World::set_targets_ramped`]).
    pub fn ramp_targets(&mut self, goal: &Joints<f64>, seconds: f64) -> Result<(), SimError> {
        let steps = self.set_targets_ramped(goal, seconds);
        self.step_n(steps)
    }

    /// Sets one servo target, refusing a value outside the joint's range; it ends any
    /// ramp under way ([`World::set_targets_ramped`]).
    pub fn set_target(&mut self, joint: JointId, angle: f64) -> Result<(), SimError> {
        let [lo, hi] = self.robot.joint_range[joint];
        if !(lo..=hi).contains(&angle) {
            return Err(SimError::TargetOutOfRange {
                joint: self.robot.joint_name(joint).to_owned(),
                value_deg: angle.to_degrees(),
                lower_deg: lo.to_degrees(),
                upper_deg: hi.to_degrees(),
            });
        }
        self.ramp = None;
        if let Some(a) = self.idx.actuator[self.robot.joints.motor_of(joint)] {
            self.data.ctrl_mut()[a] = angle;
        }
        Ok(())
    }

    /// The current servo targets (radians); a joint that follows another's motor
    /// reports its leader's.
    pub fn targets(&self) -> Joints<f64> {
        let ctrl = self.data.ctrl();
        let actuator = self.idx.actuator;
        let joints = &self.robot.joints;
        joints.from_fn(|j| {
            let motor = actuator[joints.motor_of(j)];
            ctrl[motor.expect("every joint has a motor or follows one")]
        })
    }

    /// Applies a force (newtons, world frame) at the torso's centre of mass until the
    /// next call; `[0, 0, 0]` removes it. For pushes in tests and fall data.
    pub fn push_torso(&mut self, force: [f64; 3]) {
        let b = self.idx.torso_body;
        self.data.xfrc_applied_mut()[b] = [force[0], force[1], force[2], 0.0, 0.0, 0.0];
    }

    /// Holds the torso 0.6 m above the floor, upright ("on a stand"), or lets it go.
    /// With the feet in the air each servo can be measured alone; off by default.
    pub fn set_on_stand(&mut self, on: bool) -> Result<(), SimError> {
        let id = lookup(
            self.data.model(),
            &self.robot,
            "equality",
            MjtObjBase::mjOBJ_EQUALITY,
            "stand",
        )?;
        self.data.eq_active_mut()[id] = on;
        Ok(())
    }

    /// Advances one physics step.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.step_n(1)
    }

    /// Advances `n` physics steps.
    pub fn step_n(&mut self, n: usize) -> Result<(), SimError> {
        let dt = self.config.timestep_s;
        for _ in 0..n {
            if let Some(mut r) = self.ramp {
                r.done += 1;
                let a = r.done as f64 / r.steps as f64;
                self.write_targets(&r.from.map(|j, s| s + a * (r.to[j] - s)));
                self.ramp = (r.done < r.steps).then_some(r);
            }
            if let Some(p) = self.push.as_mut()
                // Half a step early: a push that starts on a step's time includes it.
                && self.data.time() >= p.start_s - 0.5 * dt
            {
                let force = p.force_n;
                p.steps_left -= 1;
                if p.steps_left == 0 {
                    self.push = None;
                    self.push_ending = true;
                }
                self.push_torso(force);
            } else if self.push_ending {
                self.push_torso([0.0; 3]);
                self.push_ending = false;
            }
            self.data.step();
            // The positive part of each joint's actuator torque times its speed: the
            // work the motors do (what they absorb braking is not given back).
            let power: f64 = (self.data.qfrc_actuator().iter())
                .zip(self.data.qvel())
                .map(|(f, v)| (f * v).max(0.0))
                .sum();
            self.work_j += power * dt;
        }
        PHYSICS_STEPS.fetch_add(n as u64, Ordering::Relaxed);
        THREAD_PHYSICS_STEPS.with(|c| c.set(c.get() + n as u64));
        self.check_finite()
    }

    /// Advances by `seconds` of simulated time (rounded to whole steps).
    pub fn run_for(&mut self, seconds: f64) -> Result<(), SimError> {
        let n = (seconds / self.config.timestep_s).round() as usize;
        self.step_n(n)
    }

    fn check_finite(&self) -> Result<(), SimError> {
        let warn = self.data.warning();
        for (w, what) in [
            (
                mjtWarning::mjWARN_BADQACC,
                "bad accelerations (the engine reset its state)",
            ),
            (mjtWarning::mjWARN_BADQPOS, "bad positions"),
            (mjtWarning::mjWARN_BADQVEL, "bad velocities"),
        ] {
            if warn[w as usize].number > 0 {
                return Err(SimError::Diverged {
                    time_s: self.data.time(),
                    reason: what.to_owned(),
                });
            }
        }
        let q = self.data.qpos();
        if q.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged {
                time_s: self.data.time(),
                reason: "non-finite joint position".into(),
            });
        }
        Ok(())
    }

    /// The actuators' positive mechanical work since the world was built, joules: per
    /// physics step and joint, the positive part of the actuator torque times the
    /// joint speed, times the step. Differences of it measure a trial's work (the
    /// cost of transport). A joint that follows another's motor (the NAO's
    /// RHipYawPitch) is moved by its coupling, not an actuator, and adds nothing.
    pub fn positive_work_j(&self) -> f64 {
        self.work_j
    }

    /// The position gain (stiffness, N·m/rad) of the servo that drives `joint`: its
    /// own, or its leader's for a joint that follows another's motor.
    pub fn servo_stiffness(&self, joint: JointId) -> Option<f64> {
        let a = self.idx.actuator[self.robot.joints.motor_of(joint)]?;
        Some(self.data.model().actuator_gainprm()[a][0])
    }

    /// The velocity gain (damping, N·m·s/rad) of the servo that drives `joint`: its
    /// own, or its leader's for a joint that follows another's motor.
    pub fn servo_damping(&self, joint: JointId) -> Option<f64> {
        let a = self.idx.actuator[self.robot.joints.motor_of(joint)]?;
        Some(-self.data.model().actuator_biasprm()[a][2])
    }

    /// Total mass of the robot (the wall is a static body), kilograms: the file's,
    /// times `SimConfig::link_mass_scale` (and the torso's share times
    /// `torso_mass_scale`).
    pub fn robot_mass_kg(&self) -> f64 {
        self.data.model().body_subtreemass()[self.idx.torso_body]
    }

    /// The robot's weight m·g, newtons (standard gravity, MuJoCo's default).
    pub fn robot_weight_n(&self) -> f64 {
        self.robot_mass_kg() * STANDARD_GRAVITY_M_S2
    }

    /// The physics engine's version string, for run records.
    pub fn engine_version() -> String {
        let v = mujoco_rs::mujoco_c::mjVERSION_HEADER;
        format!(
            "MuJoCo {}.{}.{}",
            v / 1_000_000,
            (v / 1000) % 1000,
            v % 1000
        )
    }
}
