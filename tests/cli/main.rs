//! The command line, the learners (units, smoke runs, the CLI's run report), the plug-in learner example, and the crate's architecture rules.
//!
//! One test binary per layer (each links the crate once); the files are its modules.

#[path = "../common/mod.rs"]
mod common;

mod ac_smoke;
mod architecture;
mod commands;
mod corrupt;
mod crash;
mod learn_cli;
mod learn_grad;
mod learn_offpolicy_parts;
mod learn_smoke;
mod learn_units;
mod own_learner;
