//! A learned joint walker as a gait (`walker:DIR` of a `walk continuous` run):
//! its kept [`BoxPolicy`] run every control tick on the trial's own sensor
//! readings, observed exactly as its training environment observes them
//! (`gait_tasks::joint_walk::observation`), its targets sent as the environment
//! sends a zero-latency action.

use std::path::{Path, PathBuf};

use gait_learn::BoxPolicy;
use gait_robot::{Joints, RobotModel};
use gait_sim::{Sensors, World};
use gait_tasks::JointWalkConfig;
use gait_tasks::joint_walk::observation::{Observer, Reading};
use gait_tasks::joint_walk::{Command, LegLayout};

use crate::eval::trials::{ActivityGoal, Gait};
use crate::levels::joint_walk::{JOINT_WALKER_DIR, JOINT_WALKER_FILE};
use crate::runner::error::{Result, RunError, io, parse};

/// The environment settings a joint walker was learned with, beside its policy.
pub const JOINT_WALKER_CONFIG: &str = "joint_walker.json";

/// The walker folder of `dir`: `dir` itself when it holds a joint walker's
/// settings, else its `walker/` (a run directory); None when neither does.
pub fn joint_walker_dir(dir: &Path) -> Option<PathBuf> {
    [dir.to_path_buf(), dir.join(JOINT_WALKER_DIR)]
        .into_iter()
        .find(|d| d.join(JOINT_WALKER_CONFIG).is_file())
}

/// Writes the settings a walker is learned with into its folder.
pub fn write_joint_walker_config(dir: &Path, config: &JointWalkConfig) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(io("creating", dir))?;
    crate::runner::rundir::write_json(&dir.join(JOINT_WALKER_CONFIG), config)
}

/// A joint walker as its folder holds it: the settings it learned with, its
/// policy, and its legs on the robot it is loaded for.
pub struct SavedJointWalker {
    /// The environment's settings ([`JOINT_WALKER_CONFIG`]).
    pub config: JointWalkConfig,
    /// The kept policy ([`JOINT_WALKER_FILE`]).
    pub policy: BoxPolicy,
    /// The robot's legs as the walk reads and moves them.
    pub legs: LegLayout,
}

/// How many values the walk of `config` observes on `robot`.
pub fn observation_dim(robot: &RobotModel, config: &JointWalkConfig) -> usize {
    let legs = LegLayout::new(robot, config);
    // The observation's shape does not depend on the weight the FSRs are read over.
    Observer::new(
        &legs,
        Default::default(),
        1.0,
        robot.fsr_max_n,
        config.command_dims(),
    )
    .space()
    .dim()
}

/// Loads the walker folder `walker` for `robot`: refused, naming both sizes, when
/// its policy does not take the robot's observation or give its actions.
pub fn load_joint_walker(walker: &Path, robot: &RobotModel) -> Result<SavedJointWalker> {
    let file = walker.join(JOINT_WALKER_CONFIG);
    let text = std::fs::read_to_string(&file).map_err(io("reading", &file))?;
    let config: JointWalkConfig = serde_json::from_str(&text).map_err(parse("reading", &file))?;
    // Read back as a preset is read: every bound, the teacher's cycles against the
    // robot (a hand-edited or foreign file is refused naming its field).
    let refuse = |e: gait_tasks::TaskError| {
        RunError::argument("walker", file.display(), format!("holds {e}"))
    };
    config
        .validate(&gait_sim::SimConfig::default())
        .map_err(refuse)?;
    if let Some(r) = &config.reference {
        r.resolve(robot).map_err(refuse)?;
    }
    if let Some(g) = &config.command_reference {
        g.resolve(robot).map_err(refuse)?;
    }
    let policy = BoxPolicy::load(&walker.join(JOINT_WALKER_FILE))?;
    let legs = LegLayout::new(robot, &config);
    let observes = observation_dim(robot, &config);
    let (inputs, outputs) = (
        policy.obs_normalizer().0.len(),
        policy.action_bounds().0.len(),
    );
    if inputs != observes || outputs != legs.actuated().len() {
        return Err(RunError::argument(
            "walker",
            walker.display(),
            format!(
                "its policy takes {inputs} observations and gives {outputs} actions; {} observes \
                 {observes} and moves {} joints (is --robot the walker's?)",
                robot.name,
                legs.actuated().len()
            ),
        ));
    }
    Ok(SavedJointWalker {
        config,
        policy,
        legs,
    })
}

/// A joint walker run as a gait.
pub struct JointWalkerGait {
    name: String,
    config: JointWalkConfig,
    robot: RobotModel,
    legs: LegLayout,
    observer: Observer,
    policy: BoxPolicy,
    steps: u32,
    last_action: Vec<f32>,
    before: Option<Reading>,
    /// The heading the command's yaw rate has turned since the start, radians.
    turned_rad: f64,
    /// The activity its trials measure, if one.
    activity: Option<ActivityGoal>,
    /// The teacher's targets its actions are added to, with `feedforward`.
    feedforward: Option<gait_tasks::joint_walk::Feedforward>,
}

impl JointWalkerGait {
    /// Loads the walker of `dir` (a walker folder or its run directory) for `robot`.
    pub fn load(dir: &Path, robot: &RobotModel) -> Result<JointWalkerGait> {
        let walker = joint_walker_dir(dir).ok_or_else(|| {
            RunError::argument(
                "gait",
                dir.display(),
                format!("holds no {JOINT_WALKER_CONFIG}: not a `walk continuous` run"),
            )
        })?;
        let SavedJointWalker {
            config,
            policy,
            legs,
        } = load_joint_walker(&walker, robot)?;
        // The FSRs are read over the world's weight, known at `start`.
        let observer = Observer::new(
            &legs,
            Default::default(),
            1.0,
            robot.fsr_max_n,
            config.command_dims(),
        );
        let feedforward = gait_tasks::joint_walk::Feedforward::new(robot, &config)?;
        Ok(JointWalkerGait {
            feedforward,
            name: format!("walker:{}", dir.display()),
            last_action: vec![0.0; legs.actuated().len()],
            config,
            robot: robot.clone(),
            legs,
            observer,
            policy,
            steps: 0,
            before: None,
            turned_rad: 0.0,
            activity: None,
        })
    }

    /// A command walker's held command (or, without one, the walk's forward
    /// speed as a command); None for a walk straight on.
    fn held(&self) -> Option<Command> {
        self.config.commands.as_ref()?;
        Some(self.config.held_command.unwrap_or(Command {
            vx_m_s: self.config.target_speed_m_s,
            ..Command::default()
        }))
    }

    /// The command as the policy observes it: a command walker's three parts, the
    /// forward speed of a walk straight on.
    fn observed_command(&self) -> Vec<f64> {
        match self.held() {
            Some(held) => held.parts().to_vec(),
            None => vec![self.config.target_speed_m_s],
        }
    }

    /// This command walker measured as `goal`'s activity (its trials stop at the
    /// activity's goal and measure it as the activity's are measured), holding
    /// `command`.
    pub fn with_activity(self, goal: ActivityGoal, command: [f64; 3]) -> Result<JointWalkerGait> {
        let mut walker = self.with_command(command)?;
        walker.name = format!("{} ({})", walker.name, goal.activity.name());
        walker.activity = Some(goal);
        Ok(walker)
    }

    /// This walker holding `[vx, vy, yaw_rate]` (m/s, m/s, rad/s) as its command;
    /// refused unless it is a command walker, or outside the command's bounds.
    pub fn with_command(mut self, command: [f64; 3]) -> Result<JointWalkerGait> {
        self.hold(command, "--command")?;
        Ok(self)
    }

    /// Holds `command` from the next tick on, refused (naming `field`) unless this
    /// is a command walker and the command within its bounds.
    fn hold(&mut self, command: [f64; 3], field: &str) -> Result<()> {
        let refuse = |why: String| RunError::argument(field, format!("{command:?}"), why);
        if self.config.commands.is_none() {
            return Err(refuse(format!(
                "{} walks straight on at {} m/s and follows no command (learned without [joint_walk.task.commands])",
                self.name, self.config.target_speed_m_s
            )));
        }
        let [vx_m_s, vy_m_s, yaw_rate_rad_s] = command;
        let held = Command {
            vx_m_s,
            vy_m_s,
            yaw_rate_rad_s,
        };
        held.validate().map_err(|e| refuse(e.to_string()))?;
        self.config.held_command = Some(held);
        Ok(())
    }

    /// This walker, refused unless it follows commands (learned with
    /// `[joint_walk.task.commands]`), the refusal naming `what` needs one.
    pub fn command_walker(self, what: &str) -> Result<JointWalkerGait> {
        if self.config.commands.is_none() {
            return Err(RunError::argument(
                "walker",
                self.name.trim_start_matches("walker:"),
                format!(
                    "walks straight on at {} m/s and follows no command: {what} measures a command walker (learned with [joint_walk.task.commands], presets/command_walk.toml)",
                    self.config.target_speed_m_s
                ),
            ));
        }
        Ok(self)
    }

    /// Holds `[vx, vy, yaw_rate]` from the next tick on (a level-3 controller's
    /// command); refused as [`Self::with_command`] refuses.
    pub fn set_command(&mut self, command: [f64; 3]) -> Result<()> {
        self.hold(command, "command")
    }

    /// The phase clock after `steps` control steps, in [0, 1) (as the
    /// environment's).
    fn phase(&self) -> f64 {
        self.config.phase_after(self.steps)
    }
}

impl Gait for JointWalkerGait {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn control_dt_s(&self) -> f64 {
        self.config.control_dt_s
    }

    fn start(&mut self, world: &mut World) -> Result<()> {
        let weight = world.robot_weight_n();
        self.observer = Observer::new(
            &self.legs,
            Default::default(),
            weight,
            self.robot.fsr_max_n,
            self.config.command_dims(),
        );
        self.steps = 0;
        self.turned_rad = 0.0;
        self.last_action.fill(0.0);
        self.before = None;
        Ok(())
    }

    fn tick(&mut self, world: &mut World, sensors: &Sensors) -> Result<()> {
        let now = self.observer.read(sensors, &self.legs);
        if self.before.is_none() {
            self.observer.start_episode(&now);
        }
        let before = self.before.unwrap_or(now);
        if self.config.commands.is_some() {
            // As the environment keeps it.
            self.turned_rad =
                gait_tasks::joint_walk::leash_rad(self.turned_rad, self.observer.heading_rad(&now));
        }
        let command = self.observed_command();
        let observation = self.observer.observe(
            &self.legs,
            &now,
            &before,
            self.config.control_dt_s,
            &self.last_action,
            self.phase(),
            &command,
            self.turned_rad,
        );
        if let [_, _, yaw_rate] = command[..] {
            self.turned_rad += yaw_rate * self.config.control_dt_s;
        }
        let action = self.policy.act(&observation);
        let scale = self.config.action_scale_rad;
        let targets = match &self.feedforward {
            Some(f) => {
                // The teacher where the step ends, as the environment reads it.
                let held = self.held();
                let end = self.config.phase_after(self.steps + 1);
                let teacher = self.config.teacher_targets(held.as_ref(), end);
                let teacher = teacher.expect("a feed-forward has a teacher");
                f.targets(&self.legs, &self.robot, &teacher, &action, scale)
            }
            None => self.legs.targets(&self.robot, &action, scale),
        };
        world.set_targets_clamped(&targets);
        self.last_action = action;
        self.before = Some(now);
        self.steps += 1;
        Ok(())
    }

    /// The wall it was trained with (far): `eval` puts it there unless
    /// `--wall-distance` says otherwise.
    fn wall_distance_m(&self) -> Option<f64> {
        Some(self.config.wall_distance_m)
    }

    fn start_posture(&self) -> Option<Joints<f64>> {
        Some(*self.legs.default_posture())
    }

    fn activity(&self) -> Option<ActivityGoal> {
        self.activity
    }

    fn command(&self) -> Option<[f64; 3]> {
        self.held().map(|c| c.parts())
    }
}
