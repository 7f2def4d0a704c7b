//! `sim`: rcssserver 15.2.2 as HFO runs it (`hfo=1`, synch mode, play_on only), in process.
//!
//! # How a step works
//! [`Match::step`] runs one server cycle t → t+1 with the body commands the players sent during
//! cycle t. The stages, in rcssserver's order (`stadium.cpp:834-944`, `shared/spec/physics.md` §3):
//! 0. Clear the last cycle's per-player flags (kick, tackle, collisions).
//! 1. **Commands** (`command_effects.rs`), in a shuffled receive order (the `Order` stream): at most one body command per
//!    player, refused while frozen by a tackle. Effects are immediate: a dash debits stamina and adds
//!    to the player's acceleration; a turn computes the pending body angle (inertia, ±10 % noise);
//!    a kick tests kickability on the current positions and adds the ball acceleration (with
//!    direction/distance penalties and v12+ noise); a tackle freezes the tackler for 10 cycles and
//!    rolls its success; a goalie catch teleports the goalie beside the ball and resolves collisions.
//! 2. **resetCommandFlags**: the tackle freeze counts down.
//! 3. **Movement** (`motion.rs`, rcssserver's `_inc`) of the ball, then each player: cap the acceleration, add it, cap the
//!    speed (only when pushed), commit the pending body angle, add movement noise, add wind (off by
//!    default), handle goal posts (push out, swept reflection) while moving `p += v`, decay `v`.
//! 4. **Collisions** (`collisions.rs`): up to 10 passes of mass-free separation of overlapping circles (each object moves
//!    to the average of its proposals), then `v *= −0.1` for every object that collided. The overlap
//!    queries are answered by the collision world in [`physics`] (rapier/parry).
//! 5. `time += 1`.
//! 6. **Referee**: the HFO referee ([`rules::hfo_referee`]) may end the trial or start the next one.
//! 7. **Stamina** (`stamina.rs`): recovery/effort thresholds, stamina regained from capacity; the catch ban counts down.
//!
//! Units: metres, cycles (100 ms), velocities in m/cycle as stored after decay, angles in radians in
//! the state and degrees in commands. Frame: rcssserver's global (left team's) frame, +x toward the
//! goal HFO attacks, +y downward on a monitor.
//!
//! What is not modelled (never reached in HFO mode): play modes other than play_on, standard
//! referees, foul tackles, heterogeneous player generation (types are configurable), the
//! before_kick_off `move`, sensors and their quantisation (HFO research runs full state), neck
//! physics (`turn_neck` has no physical effect). The right team's "pending angle 0 at connect"
//! quirk of rcssserver is not reproduced: initial bodies face each side's attack direction.

mod collisions;
pub mod command;
mod command_effects;
pub mod config;
pub mod field;
mod motion;
pub mod physics;
pub mod rules;
mod stamina;
pub mod state;
mod world;

pub use command::Command;
pub use config::SimConfig;
pub use state::{
    BallState, Holder, MatchState, PlayMode, PlayerId, PlayerState, Side, Vec2, Vec2Ext,
};
pub use world::{Match, Roster, SimRng, Slot, Snapshot, StepReport};

use serde::{Deserialize, Serialize};

/// Errors of the simulation layer.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    /// A configuration value is out of range or the file does not parse.
    #[error("invalid simulation config: {0}")]
    InvalidConfig(String),
    /// The roster is not a legal team setup.
    #[error("invalid roster: {0}")]
    InvalidRoster(String),
    /// No player has this id.
    #[error("unknown player {0:?}")]
    UnknownPlayer(PlayerId),
    /// More commands than players.
    #[error("{given} commands given for {players} players")]
    TooManyCommands {
        /// Commands given.
        given: usize,
        /// Players in the match.
        players: usize,
    },
    /// A state (restored or edited) is not usable.
    #[error("invalid match state: {0}")]
    InvalidState(String),
}

/// A referee message (HFO's spelling via [`std::fmt::Display`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RefereeMessage {
    /// `IN_GAME-<side><unum>` (`IN_GAME-U-1` before anyone touched the ball).
    InGame(Holder),
    /// `GOAL-<unum>` of the last holder.
    Goal {
        /// Last holder's unum (−1 if nobody).
        unum: i32,
    },
    /// `OUT_OF_BOUNDS`.
    OutOfBounds,
    /// `CAPTURED_BY_DEFENSE-<unum>`.
    CapturedByDefense {
        /// Defender's unum.
        unum: i32,
    },
    /// `OUT_OF_TIME`.
    OutOfTime,
    /// `HFO_FINISHED`: the trial or frame limit was exceeded.
    Finished,
}

impl RefereeMessage {
    /// `true` for the messages that end a trial.
    pub fn is_terminal(self) -> bool {
        !matches!(self, RefereeMessage::InGame(_) | RefereeMessage::Finished)
    }
}

impl std::fmt::Display for RefereeMessage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RefereeMessage::InGame(Holder::Nobody) => write!(f, "IN_GAME-U-1"),
            RefereeMessage::InGame(Holder::Player(id)) => {
                write!(f, "IN_GAME-{}{}", id.side.letter(), id.unum)
            }
            RefereeMessage::Goal { unum } => write!(f, "GOAL-{unum}"),
            RefereeMessage::OutOfBounds => write!(f, "OUT_OF_BOUNDS"),
            RefereeMessage::CapturedByDefense { unum } => write!(f, "CAPTURED_BY_DEFENSE-{unum}"),
            RefereeMessage::OutOfTime => write!(f, "OUT_OF_TIME"),
            RefereeMessage::Finished => write!(f, "HFO_FINISHED"),
        }
    }
}

/// Something that happened during a step. Consumers (rewards, logs, the viewer) read these.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Event {
    /// A kick took effect.
    Kicked {
        /// Kicker.
        player: PlayerId,
    },
    /// A tackle was tried.
    Tackled {
        /// Tackler.
        player: PlayerId,
        /// The ball was pushed.
        success: bool,
    },
    /// A catch was tried (legal attempt).
    Caught {
        /// Goalie.
        player: PlayerId,
        /// The goalie got the ball.
        success: bool,
    },
    /// A command had no effect (see `reason`).
    CommandRejected {
        /// Player.
        player: PlayerId,
        /// Why.
        reason: &'static str,
    },
    /// The referee's message of the cycle.
    Referee(RefereeMessage),
    /// A new trial was placed (`resetField`).
    TrialStarted {
        /// Trial number (1-based).
        trial: u64,
    },
}
