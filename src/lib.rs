//! # halffield
//!
//! RoboCup 2D *Half Field Offense* as an in-process, seeded, bit-for-bit deterministic simulation,
//! faithful to rcssserver 15.2.2 as HFO runs it.
//!
//! Data flows one way:
//!
//! ```text
//! seed ─► sim (rcssserver model + HFO referee) ─► hfo (features, actions, rewards, Env) ─► agents / learn
//!          sim state ─► render ─► frames / video / heatmaps ─► viewer
//! ```
//!
//! - [`seed`]: one root seed split into named random streams; no global RNG.
//! - [`sim`]: the server model. Knows nothing of the layers above it.
//! - [`hfo`]: HFO's client side: trials, statuses, features, actions, rewards, tasks, `Env`/`VecEnv`.
//! - `render` (feature `render`, on by default): headless wgpu frames, video, heatmaps; `plot`:
//!   CPU-drawn learning curves.
//! - `learn` (feature `learn`, on by default): PPO, H-PPO, PAPPO, HA-PPO, the trainer and its report.
//! - `viewer` (feature `viewer`): the winit + egui window of `halffield view`, live or replay.
#![warn(missing_docs)]

pub mod agents;
pub mod fsio;
pub mod hfo;
#[cfg(feature = "learn")]
pub mod learn;
pub mod logs;
#[cfg(feature = "render")]
pub mod render;
pub mod seed;
pub mod sim;
pub mod skills;
pub mod stats;
#[cfg(feature = "viewer")]
pub mod viewer;
