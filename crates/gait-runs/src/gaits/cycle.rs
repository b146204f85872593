//! The gait cycle of a learned walker: the pose sequence its greedy policy repeats,
//! with its period, stride, duty factor and speed, and the cycle as a gait of its own
//! that runs open-loop (`cycle:FILE`).
//!
//! A walker is run greedily from the standing state before the wall it was trained
//! with; its actions are searched for the shortest period `p` such that the second
//! half of the run repeats with period `p`. A closed-loop walker that corrects its
//! heading now and then repeats only mostly: the shortest period with which at least
//! [`MIN_REPEAT_SHARE`] of the second half repeats is taken, and the cycle's poses are
//! the most frequent pose at each phase (`repeat_share` says how exact it is).
//!
//! A walker that inserts a correction now and then shifts the phase of what follows,
//! and then no period repeats: its cycle is then its dominant loop instead, the loop
//! that following each pose's most frequent successor runs into from the most frequent
//! pose ([`dominant_loop`]), if at least [`MIN_LOOP_SHARE`] of the second half's
//! transitions follow it (`repeat_share` is that share, `method` says which was
//! taken). A walker whose actions settle into neither has no cycle, and says so.

use std::path::Path;

use gait_robot::RobotModel;
use gait_sim::{SimConfig, World};
use gait_tasks::LibraryPose;
use serde::{Deserialize, Serialize};

use crate::eval::pose_sequence::PoseSequence;
use crate::eval::trials::Gait;
use crate::levels::walk::WalkerGait;
use crate::runner::error::{Result, ResultExt, RunError, io, parse};

/// The cycle file a walker's cycle is written to, in its directory.
pub const CYCLE_FILE: &str = "cycle.json";

/// A foot counts as loaded (in stance) when its force sensors carry more than this
/// share of the robot's weight.
const STANCE_SHARE: f64 = 0.05;

/// A learned walker's repeating cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cycle {
    /// The walker it was taken from.
    pub walker: String,
    /// Seconds each pose is held.
    pub action_time_s: f64,
    /// The cycle's poses, in order, with their servo targets (the file runs alone).
    pub poses: Vec<LibraryPose>,
    /// Its period, seconds.
    pub period_s: f64,
    /// Ground-truth forward distance of the centre of mass per cycle, metres, over the
    /// repeating part of the run.
    pub stride_m: f64,
    /// Share of the cycle each foot is loaded (left, right).
    pub duty_factor: [f64; 2],
    /// Speed over the repeating part, cm/s.
    pub speed_cm_s: f64,
    /// Simulated seconds the walker was run to find it.
    pub run_s: f64,
    /// The share of the second half's actions that repeat with the period: 1 for an
    /// exact cycle (absent in cycle files written before it was recorded: exact).
    #[serde(default = "exact")]
    pub repeat_share: f64,
    /// How the cycle was taken from the walker's actions (absent in cycle files written
    /// before there was a choice: a period).
    #[serde(default, skip_serializing_if = "CycleMethod::is_period")]
    pub method: CycleMethod,
}

/// How a cycle was taken from a walker's actions.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CycleMethod {
    /// The actions repeat with a period ([`dominant_period`]); the poses are the most
    /// frequent at each phase; `repeat_share` is the share of actions that repeat.
    #[default]
    Period,
    /// No period repeats; the poses are the walker's dominant loop ([`dominant_loop`]);
    /// `repeat_share` is the share of transitions that follow it.
    Loop,
}

impl CycleMethod {
    fn is_period(&self) -> bool {
        *self == CycleMethod::Period
    }
}

fn exact() -> f64 {
    1.0
}

/// The least share of a walker's second-half actions that must repeat with a period
/// for it to count as a cycle.
pub const MIN_REPEAT_SHARE: f64 = 0.8;

/// The least share of a walker's second-half transitions that must follow its dominant
/// loop for the loop to count as its cycle, when no period repeats.
pub const MIN_LOOP_SHARE: f64 = 0.5;

/// What one tick of the search run recorded.
struct Tick {
    action: usize,
    loaded: [bool; 2],
    com_x: f64,
}

/// What the search of a walker's actions found.
#[derive(Debug, Clone, PartialEq)]
pub enum Extracted {
    /// Its cycle.
    Cycle(Cycle),
    /// It fell this many simulated seconds into the run.
    Fell {
        /// When, seconds.
        at_s: f64,
    },
    /// Its actions follow neither a period nor a loop closely enough.
    NoRepeat {
        /// The largest share of second-half actions that repeat with one period (of
        /// at most a quarter of the run).
        best_period_share: f64,
        /// The share of second-half transitions that follow its dominant loop (0 if it
        /// has none).
        loop_share: f64,
    },
}

impl Extracted {
    /// The cycle, if one was found.
    pub fn cycle(self) -> Option<Cycle> {
        match self {
            Extracted::Cycle(c) => Some(c),
            _ => None,
        }
    }
}

impl std::fmt::Display for Extracted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Extracted::Cycle(c) => write!(f, "cycle {:?} ({})", c.ids(), c.exactness()),
            Extracted::Fell { at_s } => write!(f, "it fell at {at_s:.2} s"),
            Extracted::NoRepeat {
                best_period_share,
                loop_share,
            } => write!(
                f,
                "its actions do not repeat: no period repeats {:.0} % of the second half (the best {:.0} %), and its dominant loop carries {:.0} % of the transitions (fewer than asked)",
                100.0 * MIN_REPEAT_SHARE,
                100.0 * best_period_share,
                100.0 * loop_share,
            ),
        }
    }
}

/// Runs the walker in `dir` greedily for `seconds` and extracts its cycle, if its
/// actions repeat with a period or, failing that, at least `min_loop_share` of its
/// transitions follow its dominant loop; otherwise says why not.
pub fn extract(
    dir: &Path,
    robot: &RobotModel,
    sim: &SimConfig,
    seconds: f64,
    min_loop_share: f64,
) -> Result<Extracted> {
    if !(seconds.is_finite() && (1.0..=600.0).contains(&seconds)) {
        return Err(RunError::argument(
            "--seconds",
            seconds,
            "give 1 to 600 s of walking",
        ));
    }
    if !(min_loop_share > 0.0 && min_loop_share <= 1.0) {
        return Err(RunError::argument(
            "--min-loop-share",
            min_loop_share,
            "give a share in (0, 1]",
        ));
    }
    let (gait, ticks) = greedy_run(dir, robot, sim, seconds)?;
    if ticks.len() < (seconds / gait.control_dt_s()).round() as usize {
        // It fell in the tick after the last one recorded.
        return Ok(Extracted::Fell {
            at_s: (ticks.len() + 1) as f64 * gait.control_dt_s(),
        });
    }
    let n = ticks.len();
    let actions: Vec<usize> = ticks.iter().map(|t| t.action).collect();
    // Measured over the repeating half (for a period, in whole cycles, at least two:
    // the period is at most a quarter of the run): from the tick before the span to
    // its last.
    let (start, cycle, repeat_share, method) = match dominant_period(&actions, MIN_REPEAT_SHARE) {
        Some((period, share)) => {
            let start = n - (n - n / 2) / period * period;
            let poses = modal_cycle(&actions[start..], period);
            (start, poses, share, CycleMethod::Period)
        }
        None => match dominant_loop(&actions[n / 2..], min_loop_share) {
            Some((poses, share)) => (n / 2, poses, share, CycleMethod::Loop),
            None => {
                return Ok(Extracted::NoRepeat {
                    best_period_share: period_shares(&actions)
                        .map(|(_, share)| share)
                        .fold(0.0, f64::max),
                    loop_share: dominant_loop(&actions[n / 2..], 0.0).map_or(0.0, |(_, s)| s),
                });
            }
        },
    };
    let span = &ticks[start..];
    let dt = gait.control_dt_s();
    let moved = ticks[n - 1].com_x - ticks[start - 1].com_x;
    let duty =
        [0, 1].map(|k| span.iter().filter(|t| t.loaded[k]).count() as f64 / span.len() as f64);
    let library = gait.library();
    Ok(Extracted::Cycle(Cycle {
        walker: dir.display().to_string(),
        action_time_s: dt,
        period_s: cycle.len() as f64 * dt,
        stride_m: moved * cycle.len() as f64 / span.len() as f64,
        poses: cycle.iter().map(|&a| library.pose[a].clone()).collect(),
        duty_factor: duty,
        speed_cm_s: 100.0 * moved / (span.len() as f64 * dt),
        run_s: n as f64 * dt,
        repeat_share,
        method,
    }))
}

/// Runs the walker in `dir` greedily from the standing state for `seconds`, before the
/// wall it was trained with: its ticks, each recorded after its action's step, up to
/// the one in which it fell if it fell (a tick that falls is not recorded).
fn greedy_run(
    dir: &Path,
    robot: &RobotModel,
    sim: &SimConfig,
    seconds: f64,
) -> Result<(WalkerGait, Vec<Tick>)> {
    let mut gait = WalkerGait::load(dir, robot)?;
    let sim = SimConfig {
        wall_distance_m: gait.wall_distance_m().unwrap_or(sim.wall_distance_m),
        ..sim.clone()
    };
    let mut world = World::new(robot, sim).context("building the simulated world")?;
    let steps = world
        .config()
        .steps_per(gait.control_dt_s(), "action time")?;
    let weight_n = world.robot_weight_n();
    gait.start(&mut world)?;
    let n = (seconds / gait.control_dt_s()).round() as usize;
    let mut ticks = Vec::with_capacity(n);
    // One reading a tick, as under eval: the reading after a step is the next tick's.
    let mut s = world.sense();
    for _ in 0..n {
        gait.tick(&mut world, &s)?;
        world.step_n(steps)?;
        if world.ground_truth().fell {
            break;
        }
        let after = world.sense();
        ticks.push(Tick {
            action: gait.last_action().ok_or(RunError::Internal {
                what: "a walker's tick sets an action",
            })?,
            loaded: [0, 1].map(|k| after.fsr[k].total() > STANCE_SHARE * weight_n),
            com_x: world.ground_truth().com[0],
        });
        s = after;
    }
    Ok((gait, ticks))
}

/// The poses that come before each pose in the walker of `dir`'s greedy run of
/// `seconds` from the standing state: pose id → the ids of the poses it followed (a
/// pose held on is not counted), the most frequent first (ties: the smaller id). The
/// poses a pose "will follow" in that walker's gait.
pub fn predecessors(
    dir: &Path,
    robot: &RobotModel,
    sim: &SimConfig,
    seconds: f64,
) -> Result<std::collections::BTreeMap<u8, Vec<u8>>> {
    use std::collections::BTreeMap;
    let (gait, ticks) = greedy_run(dir, robot, sim, seconds)?;
    let id = |t: &Tick| gait.library().pose[t.action].id;
    let mut counts: BTreeMap<u8, BTreeMap<u8, usize>> = BTreeMap::new();
    for w in ticks.windows(2) {
        let (a, b) = (id(&w[0]), id(&w[1]));
        if a != b {
            *counts.entry(b).or_default().entry(a).or_default() += 1;
        }
    }
    Ok(counts
        .into_iter()
        .map(|(b, before)| {
            let mut before: Vec<(u8, usize)> = before.into_iter().collect();
            before.sort_by(|x, y| y.1.cmp(&x.1).then(x.0.cmp(&y.0)));
            (b, before.into_iter().map(|(a, _)| a).collect())
        })
        .collect())
}

/// The dominant loop of `actions`: from the most frequent action, follow each action's
/// most frequent successor until an action comes round again; the loop is what lies
/// between (ties: the smallest action). Returned with the share of the transitions of
/// `actions` that follow it (from an action of the loop to its successor in the loop),
/// if that share is at least `min_share`. A walker that repeats a cycle and now and
/// then inserts a correction, which shifts the phase of what follows, still follows its
/// loop in most transitions.
///
/// ```
/// use gait_runs::cycle::dominant_loop;
/// // 1, 2, 3 over and over, with a correction (7) inserted now and then.
/// let mut a = Vec::new();
/// for k in 0..12 {
///     a.extend([1, 2, 3]);
///     if k % 4 == 3 {
///         a.push(7);
///     }
/// }
/// let (cycle, share) = dominant_loop(&a, 0.5).unwrap();
/// assert_eq!(cycle, vec![1, 2, 3]);
/// assert!(share > 0.8 && share < 1.0);
/// assert_eq!(dominant_loop(&[4, 5, 6, 7, 8], 0.5), None); // nothing comes round
/// ```
pub fn dominant_loop(actions: &[usize], min_share: f64) -> Option<(Vec<usize>, f64)> {
    use std::collections::BTreeMap;
    let most = |counts: BTreeMap<usize, usize>| {
        counts
            .into_iter()
            .max_by(|(a, x), (b, y)| x.cmp(y).then(b.cmp(a)))
            .map(|(a, _)| a)
    };
    let mut successors: BTreeMap<usize, BTreeMap<usize, usize>> = BTreeMap::new();
    for w in actions.windows(2) {
        *successors.entry(w[0]).or_default().entry(w[1]).or_default() += 1;
    }
    let next: BTreeMap<usize, usize> = successors
        .into_iter()
        .filter_map(|(a, counts)| Some((a, most(counts)?)))
        .collect();
    let mut frequency = BTreeMap::new();
    for &a in actions {
        *frequency.entry(a).or_insert(0) += 1;
    }
    let mut path = vec![most(frequency)?];
    let first = loop {
        let a = *next.get(path.last()?)?;
        if let Some(i) = path.iter().position(|&p| p == a) {
            break i;
        }
        path.push(a);
    };
    let cycle = path.split_off(first);
    let on_loop = actions
        .windows(2)
        .filter(|w| {
            cycle
                .iter()
                .position(|&a| a == w[0])
                .is_some_and(|i| cycle[(i + 1) % cycle.len()] == w[1])
        })
        .count();
    let share = on_loop as f64 / (actions.len() - 1) as f64;
    (share >= min_share - 1e-12).then_some((cycle, share))
}

/// The shortest period `p` (at most a quarter of the run) with which at least
/// `min_share` of the second half of `actions` repeats (`tail[i] == tail[i - p]`), and
/// that share.
///
/// ```
/// use gait_runs::cycle::dominant_period;
/// let mut a = vec![0, 5];
/// a.extend([1, 2].repeat(19));
/// assert_eq!(dominant_period(&a, 1.0), Some((2, 1.0)));
/// a[31] = 7; // one heading correction
/// assert_eq!(dominant_period(&a, 1.0), None);
/// let (p, share) = dominant_period(&a, 0.8).unwrap();
/// assert_eq!(p, 2);
/// assert!(share > 0.8 && share < 1.0);
/// ```
pub fn dominant_period(actions: &[usize], min_share: f64) -> Option<(usize, f64)> {
    period_shares(actions).find(|&(_, share)| share >= min_share - 1e-12)
}

/// Each period `p` up to a quarter of `actions`, shortest first, with the share of the
/// second half that repeats with it.
fn period_shares(actions: &[usize]) -> impl Iterator<Item = (usize, f64)> + '_ {
    let n = actions.len();
    let tail = &actions[n / 2..];
    (1..=n / 4)
        .take_while(move |&p| tail.len() > p)
        .map(move |p| {
            let same = (p..tail.len()).filter(|&i| tail[i] == tail[i - p]).count();
            (p, same as f64 / (tail.len() - p) as f64)
        })
}

/// The most frequent action at each phase of `period` over `span` (ties: the
/// smallest action), phases counted from the span's start.
fn modal_cycle(span: &[usize], period: usize) -> Vec<usize> {
    (0..period)
        .map(|phase| {
            let mut counts: std::collections::BTreeMap<usize, usize> = Default::default();
            for &a in span.iter().skip(phase).step_by(period) {
                *counts.entry(a).or_default() += 1;
            }
            counts
                .into_iter()
                .max_by(|(a, x), (b, y)| x.cmp(y).then(b.cmp(a)))
                .map_or(0, |(a, _)| a)
        })
        .collect()
}

impl Cycle {
    /// Reads a cycle file of `robot`; one without poses, with an impossible action
    /// time or with a pose whose joint is missing, not finite or outside its range (as
    /// a pose library is checked) is refused, naming the file, the field and the value.
    pub fn load(path: &Path, robot: &RobotModel) -> Result<Cycle> {
        let text = std::fs::read_to_string(path).map_err(io("reading cycle", path))?;
        let cycle: Cycle =
            serde_json::from_str(&text).map_err(parse("invalid cycle file", path))?;
        let t = cycle.action_time_s;
        let rule = gait_tasks::check_action_time(t).err();
        if cycle.poses.is_empty() || rule.is_some() {
            return Err(RunError::Parse {
                what: "invalid cycle file",
                path: path.to_owned(),
                message: format!(
                    "{} poses at action_time_s = {t}: give at least one pose; {}",
                    cycle.poses.len(),
                    rule.unwrap_or_else(|| "its action time is".to_owned())
                ),
            });
        }
        for (i, p) in cycle.poses.iter().enumerate() {
            p.targets_in_range(robot).map_err(|e| RunError::Parse {
                what: "invalid cycle file",
                path: path.to_owned(),
                message: format!("poses[{i}]: {e}"),
            })?;
        }
        Ok(cycle)
    }

    /// The cycle as a gait: its poses in turn, open-loop, each for the action time.
    pub fn gait(&self, name: &str, robot: &RobotModel) -> Result<Box<dyn Gait>> {
        let poses = self
            .poses
            .iter()
            .map(|p| p.targets(robot))
            .collect::<std::result::Result<Vec<_>, _>>()
            .with_context(|| name.to_owned())?;
        Ok(Box::new(PoseSequence::new(
            name.to_owned(),
            poses,
            self.action_time_s,
        )))
    }

    /// How exactly the walker follows it, in words: "period, 92 % of actions repeat"
    /// or "loop, 55 % of transitions".
    pub fn exactness(&self) -> String {
        let share = 100.0 * self.repeat_share;
        match self.method {
            CycleMethod::Period => format!("period, {share:.0} % of actions repeat"),
            CycleMethod::Loop => format!("loop, {share:.0} % of transitions"),
        }
    }

    /// Its pose ids, in order.
    pub fn ids(&self) -> Vec<u8> {
        self.poses.iter().map(|p| p.id).collect()
    }
}

/// One walker's cycle in a reproduction, and how it walks open-loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleRow {
    /// The walker's action time, seconds.
    pub action_time_s: f64,
    /// Its cycle, if its actions repeat.
    pub cycle: Option<Cycle>,
    /// The cycle open-loop over the walker's trials from the exact standing state.
    pub trials: Option<crate::eval::trials::EvalSummary>,
    /// The cycle open-loop over the walker's harder trials (perturbed start, noise).
    pub robust: Option<crate::eval::trials::EvalSummary>,
}

/// The cycles file of a reproduction's `walk/`.
pub const CYCLES_FILE: &str = "cycles.json";

/// Extracts the cycle of every walker of a walk run in `walk_dir` (writing each
/// walker's `cycle.json`), and runs each cycle open-loop over `trials` and `robust`.
pub fn cycles_of_run(
    walk_dir: &Path,
    robot: &RobotModel,
    sim: &SimConfig,
    trials: &crate::eval::trials::TrialConfig,
    robust: &crate::eval::trials::TrialConfig,
) -> Result<Vec<CycleRow>> {
    use rayon::prelude::*;
    let dirs = crate::levels::walk_run::walker_dirs(walk_dir)?;
    dirs.par_iter()
        .map(|dir| {
            let walker = WalkerGait::load(dir, robot)?;
            let action_time_s = walker.action_time_s();
            let Some(cycle) =
                extract(dir, robot, sim, trials.seconds.max(1.0), MIN_LOOP_SHARE)?.cycle()
            else {
                return Ok(CycleRow {
                    action_time_s,
                    cycle: None,
                    trials: None,
                    robust: None,
                });
            };
            crate::runner::rundir::write_json(&dir.join(CYCLE_FILE), &cycle)?;
            let name = format!("cycle:{}", dir.join(CYCLE_FILE).display());
            let run = |config: &crate::eval::trials::TrialConfig| -> Result<_> {
                let mut gait = cycle.gait(&name, robot)?;
                Ok(
                    crate::eval::trials::evaluate(gait.as_mut(), robot, sim, config, &mut |_| {})?
                        .summary,
                )
            };
            Ok(CycleRow {
                action_time_s,
                trials: Some(run(trials)?),
                robust: Some(run(robust)?),
                cycle: Some(cycle),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_loop_says_so_in_its_file_and_a_period_reads_as_before() {
        let cycle = Cycle {
            walker: "w".into(),
            action_time_s: 0.2,
            poses: Vec::new(),
            period_s: 0.6,
            stride_m: 0.05,
            duty_factor: [0.5, 0.9],
            speed_cm_s: 4.5,
            run_s: 40.0,
            repeat_share: 0.55,
            method: CycleMethod::Loop,
        };
        let json = serde_json::to_value(&cycle).unwrap();
        assert_eq!(json["method"], "loop");
        assert_eq!(cycle.exactness(), "loop, 55 % of transitions");
        // A file of a period (and one written before the method was recorded) has no
        // "method" and reads back as a period.
        let mut period = json.clone();
        period.as_object_mut().unwrap().remove("method");
        let back: Cycle = serde_json::from_value(period).unwrap();
        assert_eq!(back.method, CycleMethod::Period);
        assert!(serde_json::to_value(&back).unwrap().get("method").is_none());
        assert_eq!(back.exactness(), "period, 55 % of actions repeat");
    }

    #[test]
    fn the_dominant_loop_skips_what_breaks_it_and_refuses_too_little() {
        // 3 → 1 → 2 → 3 is the loop from the most frequent pose, 3; the detour 1 → 4 is
        // taken less often than 1 → 2.
        let a = [3, 1, 2, 3, 1, 4, 3, 1, 2, 3, 1, 2, 3];
        let (cycle, share) = dominant_loop(&a, 0.5).unwrap();
        assert_eq!(cycle, vec![3, 1, 2]);
        assert!((share - 10.0 / 12.0).abs() < 1e-12, "{share}");
        assert_eq!(dominant_loop(&a, 0.9), None);
        // A walker that holds one pose: a loop of one.
        assert_eq!(dominant_loop(&[5, 5, 5], 0.5), Some((vec![5], 1.0)));
        assert_eq!(dominant_loop(&[], 0.5), None);
        assert_eq!(dominant_loop(&[5], 0.5), None);
    }
}
