//! `hfo`: Half Field Offense on top of the simulation — HFO's client side and environment.
//!
//! # How it works
//! 1. Tasks (`tasks.rs`): a [`TaskConfig`] names the teams, features, reward, step semantics and server
//!    parameters of a scenario; presets cover the literature's tasks.
//! 2. Actions (`actions.rs`): [`Action`] turns HFO actions into the server commands librcsc would send, through the body
//!    skills of [`crate::skills`] for the mid- and high-level actions.
//! 3. [`features`] computes HFO's low- and high-level state features as pure functions of the state.
//! 4. [`rewards`] computes named reward terms as a pure function of the transition.
//! 5. [`Env`] and [`VecEnv`] run the match: reset/step with `terminated` and `truncated` kept apart.

pub(crate) mod actions;
pub(crate) mod env;
pub mod features;
pub mod fuzz;
pub mod npc;
pub mod rewards;
pub mod spec;
pub(crate) mod tasks;
pub(crate) mod vec_env;

pub use actions::{Action, ActionError, denormalize_target, to_command};
pub use env::{CycleRecord, Env, EnvError, EnvSnapshot, Step, StepInfo};
pub use features::FeatureSet;
pub use tasks::{NpcParams, PRESETS, StepMode, SuccessRule, TaskConfig};
pub use vec_env::{Autoreset, VecEnv};

use serde::{Deserialize, Serialize};

use crate::sim::RefereeMessage;

/// HFO's episode status (`common.hpp`): `IN_GAME=0 … SERVER_DOWN=5`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum Status {
    /// The trial goes on.
    #[default]
    InGame,
    /// The offense scored.
    Goal,
    /// The defense got the ball.
    CapturedByDefense,
    /// The ball left the HFO half.
    OutOfBounds,
    /// The trial or untouched time ran out.
    OutOfTime,
    /// The run is over (trial/frame limit: HFO_FINISHED).
    ServerDown,
}

impl Status {
    /// All statuses, in HFO's numbering.
    pub const ALL: [Status; 6] = [
        Status::InGame,
        Status::Goal,
        Status::CapturedByDefense,
        Status::OutOfBounds,
        Status::OutOfTime,
        Status::ServerDown,
    ];

    /// The status a referee message means (HFO's `common.hpp` parsing). No message = in game.
    pub fn from_message(m: Option<RefereeMessage>) -> Status {
        match m {
            Some(RefereeMessage::Goal { .. }) => Status::Goal,
            Some(RefereeMessage::CapturedByDefense { .. }) => Status::CapturedByDefense,
            Some(RefereeMessage::OutOfBounds) => Status::OutOfBounds,
            Some(RefereeMessage::OutOfTime) => Status::OutOfTime,
            Some(RefereeMessage::Finished) => Status::ServerDown,
            Some(RefereeMessage::InGame(_)) | None => Status::InGame,
        }
    }

    /// Any status but `InGame`.
    pub fn is_terminal(self) -> bool {
        self != Status::InGame
    }

    /// HFO's name (`GOAL`, `OUT_OF_TIME`, …).
    pub fn hfo_name(self) -> &'static str {
        match self {
            Status::InGame => "IN_GAME",
            Status::Goal => "GOAL",
            Status::CapturedByDefense => "CAPTURED_BY_DEFENSE",
            Status::OutOfBounds => "OUT_OF_BOUNDS",
            Status::OutOfTime => "OUT_OF_TIME",
            Status::ServerDown => "SERVER_DOWN",
        }
    }

    /// The spelling of the traces' `agent_status_after_step` column (`InGame`, `Goal`, …).
    pub fn trace_name(self) -> &'static str {
        match self {
            Status::InGame => "InGame",
            Status::Goal => "Goal",
            Status::CapturedByDefense => "CapturedByDefense",
            Status::OutOfBounds => "OutOfBounds",
            Status::OutOfTime => "OutOfTime",
            Status::ServerDown => "ServerDown",
        }
    }
}
