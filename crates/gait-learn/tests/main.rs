//! The integration tests of `gait-learn`, one test binary (`cargo test -p gait-learn --test learn`):
//! each file beside this one is a module of it, so that the tests link once.

mod box_onnx;
mod common;
mod dqn_config;
mod dqn_learn;
mod dqn_resume;
mod kernel;
mod nn;
mod ppo;
mod runs;
mod supervised;
