//! Placeholder until the DQN benchmarks are written.
fn main() {}
