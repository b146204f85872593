//! The integration tests of `gait-runs`, one test binary (`cargo test -p gait-runs --test runs`):
//! each file beside this one is a module of it, so that the tests link once.

mod activity_trials;
mod baseline_modes;
mod baseline_pinned;
mod layers;
mod level;
mod level_box;
mod odometry;
mod walk_checks;
