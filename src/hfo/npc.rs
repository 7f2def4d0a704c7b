//! Scripted players (NPCs) as the environment sees them: the trait an env drives.
//!
//! # How it works
//! 1. An [`Npc`] reads the full state and returns its body command each cycle, drawing any
//!    randomness from the `Npc` stream the env hands it (one stream per NPC slot).
//! 2. [`NpcFactory`] builds the NPC for a slot (offense teammate, goalie, field defender); an
//!    [`crate::hfo::Env`] takes one at construction, so the `agents` module (which depends on `hfo`)
//!    can supply its Agent2D-like players (`agents::Agent2dNpcs`, what `Env::new` uses) without
//!    `hfo` depending on it.

use crate::hfo::tasks::TaskConfig;
use crate::seed::Rng;
use crate::sim::Command;
use crate::sim::config::SimConfig;
use crate::sim::state::MatchState;

/// The role of an NPC slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NpcRole {
    /// Offense teammate.
    Attacker,
    /// The defense goalie (right unum 1).
    Goalie,
    /// A defense field player.
    Defender,
}

/// A scripted player.
pub trait Npc: Send {
    /// The body command for this cycle. `me` is the NPC's index in `state.players`.
    fn act(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, rng: &mut Rng) -> Command;
    /// Called when a new trial starts.
    fn reset(&mut self) {}
    /// The player's memory (everything its future commands depend on besides the state and its
    /// rng) as JSON, for a training checkpoint ([`crate::hfo::Env::snapshot`]). `None`, the
    /// default, says it cannot be saved (a plugged-in player whose memory is unknown).
    fn save(&self) -> Option<serde_json::Value> {
        None
    }
    /// Restores what [`Npc::save`] gave; the error says what did not fit.
    fn load(&mut self, state: &serde_json::Value) -> Result<(), String> {
        let _ = state;
        Err("this scripted player cannot restore a saved state".into())
    }
}

/// [`Npc::save`] for a player whose whole value is its memory.
pub fn save_serde<T: serde::Serialize>(npc: &T) -> Option<serde_json::Value> {
    serde_json::to_value(npc).ok()
}

/// [`Npc::load`] for a player whose whole value is its memory.
pub fn load_serde<T: serde::de::DeserializeOwned>(
    npc: &mut T,
    state: &serde_json::Value,
) -> Result<(), String> {
    *npc = T::deserialize(state).map_err(|e| e.to_string())?;
    Ok(())
}

/// Builds the NPC of a slot from the task (its NPC settings `task.npc` and HFO's `--fullstate`
/// switch `task.fullstate`).
pub trait NpcFactory: Send + Sync {
    /// A new NPC for `role`.
    fn make(&self, role: NpcRole, task: &TaskConfig) -> Box<dyn Npc>;
}

/// A shared factory builds like the one it points to (so that `VecEnv` can hand one factory to
/// every env on every thread).
impl<F: NpcFactory + ?Sized> NpcFactory for std::sync::Arc<F> {
    fn make(&self, role: NpcRole, task: &TaskConfig) -> Box<dyn Npc> {
        (**self).make(role, task)
    }
}
