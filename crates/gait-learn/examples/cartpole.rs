//! Placeholder until the CartPole benchmark program is written.
fn main() {}
