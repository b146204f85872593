//! The integration tests of `gait-sim`, one test binary (`cargo test -p gait-sim --test sim`):
//! each file beside this one is a module of it, so that the tests link once.

mod common;
mod every_robot;
mod odometry;
mod randomise;
mod standing;
mod terrain;
mod world;
