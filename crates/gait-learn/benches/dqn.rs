//! Hot paths of the DQN on the paper's two Q-networks, single-threaded:
//! `dqn_step/*` is one training step (batch 30: forward on the 30 next
//! states, forward and backward on the 30 states, one Adam step), `act/*` one
//! single-state greedy action. `*_portable/*` are the same on the portable
//! matrix kernel (`gaitlab --deterministic`).

use criterion::{Criterion, criterion_group, criterion_main};
use gait_env::{ActionMask, BoxSpace, Discrete, Env, EnvError, EnvId, Reward, Step};
use gait_learn::dqn::{Dqn, DqnConfig, TrainControl, train};
use gait_learn::nn::{Activation, Kernel, OptimizerConfig};

/// An environment of the given sizes with pseudo-random observations, to
/// fill the replay memory.
struct Sized {
    id: EnvId,
    space: BoxSpace,
    n_actions: Discrete,
    t: u32,
}

impl Sized {
    fn new(obs: usize, n_actions: usize) -> Self {
        Self {
            id: EnvId::new("Sized", 0),
            space: BoxSpace::new(vec![-1.0; obs], vec![1.0; obs]),
            n_actions: Discrete::new(n_actions),
            t: 0,
        }
    }
    fn observation(&self) -> Vec<f32> {
        (0..self.space.dim())
            .map(|i| ((self.t as f32) * 0.37 + i as f32).sin())
            .collect()
    }
}

impl Env for Sized {
    type Info = ();
    fn id(&self) -> &EnvId {
        &self.id
    }
    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }
    type Space = Discrete;
    fn action_space(&self) -> &Discrete {
        &self.n_actions
    }
    fn action_mask(&self) -> ActionMask {
        ActionMask::all(self.n_actions.n())
    }
    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        Ok(self.observation())
    }
    fn step(&mut self, _action: usize) -> Result<Step<()>, EnvError> {
        self.t += 1;
        let terminated = self.t.is_multiple_of(17);
        let reward = Reward::new().with("goal", if terminated { 10.0 } else { 0.0 });
        Ok(Step {
            observation: self.observation(),
            reward,
            terminated,
            truncated: false,
            info: (),
        })
    }
}

/// Benchmarks `dqn_step/{name}` and `act/{name}` on the Q-network
/// `obs-{hidden}(tanh)-actions(output)`, after 100 steps that fill the
/// 60-transition replay memory.
fn bench_net(
    c: &mut Criterion,
    name: &str,
    obs: usize,
    hidden: [usize; 2],
    actions: usize,
    output: Activation,
) {
    let mut config = DqnConfig::paper();
    config.optimizer = OptimizerConfig::adam(1e-3);
    config.q_network.hidden_units = hidden.to_vec();
    config.q_network.output_activation = output;
    config.total_steps = 100;
    let mut env = Sized::new(obs, actions);
    let suffix = match Kernel::current() {
        Kernel::Fast => "",
        Kernel::Portable => "_portable",
    };
    let mut dqn = Dqn::new(config, 0, &env).unwrap();
    train(&mut dqn, &mut env, &TrainControl::default()).unwrap();
    c.bench_function(&format!("dqn_step{suffix}/{name}"), |b| {
        b.iter(|| dqn.update().unwrap())
    });
    let mut policy = dqn.policy();
    let state = env.observation();
    let mask = ActionMask::all(actions);
    c.bench_function(&format!("act{suffix}/{name}"), |b| {
        b.iter(|| policy.act(std::hint::black_box(&state), &mask))
    });
}

fn dqn(c: &mut Criterion) {
    // The paper's level-1 and level-2 Q-networks.
    bench_net(c, "pose_net", 4, [165, 120], 20, Activation::Linear);
    bench_net(c, "walk_net", 11, [150, 120], 12, Activation::Relu);
    Kernel::Portable.select();
    bench_net(c, "pose_net", 4, [165, 120], 20, Activation::Linear);
    bench_net(c, "walk_net", 11, [150, 120], 12, Activation::Relu);
    Kernel::Fast.select();
}

criterion_group!(benches, dqn);
criterion_main!(benches);
