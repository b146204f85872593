//! The gaits, over the levels: every gait by name, whatever level made it
//! ([`by_name`], re-exported here), a learned walker's repeating cycle and the cycle
//! as a gait ([`cycle`]), and the robustness table of gaits on terrains and pushes
//! ([`robustness`]).

pub mod by_name;
pub mod cycle;
pub mod robustness;

pub use by_name::*;
