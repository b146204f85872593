//! The levels, over evaluation: each level with its preset table and its run. Level
//! 1, the poses ([`poses`]); level 2, walking ([`walk`], its run [`walk_run`]) and the
//! other activities ([`activity`], run side by side by [`schedule`]); level 3, the
//! task ([`goto`]); Table 3's ablation rows ([`ablation`]); the walk by continuous
//! control ([`joint_walk`], its walker [`joint_walker`] and its export
//! [`joint_walker_export`], its step in `reproduce` [`joint_walk_run`], the ZMP engine
//! as its teacher [`teacher`]), the command walker's moves ([`command_walker`]), `goto` over it ([`command_goto`])
//! and its moves as the learned task's activities ([`command_moves`]).

pub mod ablation;
pub mod activity;
pub mod command_goto;
pub mod command_moves;
pub mod command_walker;
pub mod goto;
pub mod joint_walk;
pub mod joint_walk_run;
pub mod joint_walker;
pub mod joint_walker_export;
pub mod poses;
pub mod schedule;
pub mod teacher;
pub mod walk;
pub mod walk_run;
