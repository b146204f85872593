//! The integration tests of `gaitlab`, one test binary (`cargo test -p gaitlab --test cli`):
//! each file beside this one is a module of it, so that the tests link once.

mod activity;
mod baseline;
mod baseline_load;
mod common;
mod deterministic;
mod export;
mod install;
mod poses;
mod read_only;
mod reproduce;
mod robots;
mod stand;
mod terrain;
mod tuned_pinned;
mod view;
mod walk;
mod walk_continuous;
