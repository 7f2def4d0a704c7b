//! The server model: closed-form values of every rule, invariants over long random rollouts, determinism by bit pattern, and conformance to HFO's per-cycle traces (replayed through the env too).
//!
//! One test binary per layer (each links the crate once); the files are its modules.

#[path = "../common/mod.rs"]
mod common;

mod closed_form;
mod determinism;
mod invariants;
mod trace_conformance;
mod trace_replay;
