//! The scripted players of HFO's "base" team (Agent2D-like), and the env constructors that use them.
//!
//! # How it works
//! 1. [`Agent2dNpcs`] is the [`NpcFactory`] that fills every NPC slot of a task: the [`Goalie`]
//!    (with the task's no-op weakening), field [`Defender`]s and offense [`Attacker`] teammates.
//!    With the task's `fullstate` on they decide on the exact state (HFO's `--fullstate`); off,
//!    each is wrapped in [`perception::Perceiving`] and decides on what HFO's NPC would perceive
//!    through see messages.
//! 2. [`Env::new`] and [`VecEnv::new`] build envs with these players: they are the faithful
//!    default. They are defined here, not in `hfo`, because the players are a layer above `hfo` in
//!    the data flow (`hfo` knows only the [`crate::hfo::npc`] trait); a user who wants other
//!    players passes a factory to [`Env::with_npcs`] / [`VecEnv::with_npcs`].

pub mod attacker;
pub mod basic_move;
pub mod defender;
pub mod formation;
pub mod goalie;
pub mod perception;

use std::sync::Arc;

pub use attacker::Attacker;
pub use defender::Defender;
pub use goalie::{Goalie, GoalieConfig, NoopRule};

use crate::hfo::npc::{Npc, NpcFactory, NpcRole};
use crate::hfo::{Env, EnvError, TaskConfig, VecEnv};

/// The scripted players of HFO's "base" team: the Agent2D-like [`Goalie`] (with the task's no-op
/// probability), [`Defender`]s and [`Attacker`] teammates.
#[derive(Clone, Copy, Debug, Default)]
pub struct Agent2dNpcs;

impl NpcFactory for Agent2dNpcs {
    fn make(&self, role: NpcRole, task: &TaskConfig) -> Box<dyn Npc> {
        use perception::Perceiving;
        let params = &task.npc;
        let goalie = || {
            Goalie::new(GoalieConfig {
                noop: if params.goalie_noop_seed_code {
                    NoopRule::SeedCode
                } else {
                    NoopRule::Probability(params.goalie_noop_prob)
                },
                ball_noise: params.goalie_ball_noise,
            })
        };
        match (role, task.fullstate) {
            (NpcRole::Goalie, true) => Box::new(goalie()),
            (NpcRole::Goalie, false) => Box::new(Perceiving::new(goalie())),
            (NpcRole::Defender, true) => Box::new(Defender::default()),
            (NpcRole::Defender, false) => Box::new(Perceiving::new(Defender::default())),
            (NpcRole::Attacker, true) => Box::new(Attacker::default()),
            (NpcRole::Attacker, false) => Box::new(Perceiving::new(Attacker::default())),
        }
    }
}

impl Env {
    /// An env of `task` whose scripted players are HFO's Agent2D-like [`Agent2dNpcs`] (the
    /// faithful default; [`Env::with_npcs`] takes others).
    pub fn new(task: TaskConfig) -> Result<Env, EnvError> {
        Env::with_npcs(task, Box::new(Agent2dNpcs))
    }
}

impl VecEnv {
    /// `n` envs of `task` on `threads` threads in all (1 = the calling thread only; more needs the
    /// `parallel` feature and starts `min(threads, n) − 1` worker threads that live as long as the
    /// `VecEnv`), with [`Agent2dNpcs`] (as [`Env::new`]; [`VecEnv::with_npcs`] takes others).
    pub fn new(task: &TaskConfig, n: usize, threads: usize) -> Result<VecEnv, EnvError> {
        VecEnv::with_npcs(task, n, threads, Arc::new(Agent2dNpcs))
    }
}
