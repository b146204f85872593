//! The integration tests of `gait-walk`, one test binary (`cargo test -p gait-walk --test walk`):
//! each file beside this one is a module of it, so that the tests link once.

mod engine;
mod kinematics;
mod omni;
mod pinned;
mod preview;
mod touchdown;
