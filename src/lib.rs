//! # halffield
//!
//! RoboCup 2D *Half Field Offense* as an in-process, seeded, bit-for-bit deterministic simulation,
//! faithful to rcssserver 15.2.2 as HFO runs it, with HFO's client side, its scripted players, a
//! headless renderer, a viewer and the learners of the literature.
//!
//! ```no_run
//! use halffield::prelude::*;
//!
//! // The faithful env: HFO's task, with the Agent2D-like goalie of HFO's base team.
//! let mut env = Env::new(TaskConfig::preset("against-keeper").unwrap())?;
//! let mut policy = halffield::agents::builtin("chase").unwrap();
//! let report = evaluate(&mut env, policy.as_mut(), "chase", 100, 0, |_| {})?;
//! println!("goal rate {:.3}", report.success_rate);
//! # Ok::<(), EnvError>(())
//! ```
//!
//! ## How it works: the data flow
//!
//! Data flows one way; a module imports only modules to its left (checked by
//! `tests/architecture.rs`):
//!
//! ```text
//! seed ─► sim ─► skills ─► hfo ─► agents ─► logs, learn            (stats, fsio: leaves)
//!          │                 Env::new = hfo's Env + agents' Agent2D players
//!          └── sim state ─► render ─► frames / video / heatmaps / plots ─► viewer
//! ```
//!
//! | module | what it holds | imports of ours |
//! |---|---|---|
//! | [`seed`] | one root seed split into named random streams; no global RNG | — |
//! | [`stats`], [`fsio`] | the Wilson interval; the one atomic file write and the checksum seal of text files | — |
//! | [`sim`] | rcssserver's cycle as a numbered list of stages, the HFO referee; rapier stays in `sim::physics` | `seed` |
//! | [`skills`] | librcsc's body skills (go to point, intercept, smart kick, hold, dribble, shoot) on a [`skills::Body`] view, and the one kickable test | `sim` |
//! | [`hfo`] | HFO's client side: trials, statuses, features, actions, rewards, tasks, `Env`/`VecEnv`, the NPC trait | `sim`, `skills` |
//! | [`agents`] | policies and their registry, the Agent2D-like NPCs, the one episode loop ([`agents::rollout`]), the papers' evaluation | `hfo`, `skills` |
//! | [`logs`] | HFO trace CSVs and their replay, recordings, `.rcg` game logs | `agents`, `hfo`, `sim` |
//! | `render` (feature `render`, default) | headless wgpu frames, video sinks, heatmaps, CPU plots; reads state, never writes it | `sim` |
//! | `learn` (feature `learn`, default) | PPO, H-PPO, PAPPO, HA-PPO, and the off-policy DDPG, TD3, SAC, PA-DDPG (`learn::ac`), on hand-written MLPs; the trainers; a consumer of the public env API | `hfo`, `agents` |
//! | `viewer` (feature `viewer`) | the winit + egui window of `halffield view` | everything; nothing imports it |
//!
//! The `halffield` binary (`src/bin/halffield/`) holds the command line, one file per subcommand,
//! and the run report of `train`. [`prelude`] is what a user of the environment imports.
#![warn(missing_docs)]

pub mod agents;
pub mod fsio;
pub mod hfo;
#[cfg(feature = "learn")]
pub mod learn;
pub mod logs;
pub mod prelude;
#[cfg(feature = "render")]
pub mod render;
pub mod seed;
pub mod sim;
pub mod skills;
pub mod stats;
#[cfg(feature = "viewer")]
pub mod viewer;

/// The README's Rust examples, compiled and run by `cargo test --doc`.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
