//! The integration tests of `gait-tasks`, one test binary (`cargo test -p gait-tasks --test tasks`):
//! each file beside this one is a module of it, so that the tests link once.

mod joint_walk;
mod pose_env;
mod walk_env;
