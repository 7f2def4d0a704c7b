//! The scripted players: the Agent2D-like goalie's scenarios and the all-scripted games' rates against HFO's.
//!
//! One test binary per layer (each links the crate once); the files are its modules.

#[path = "../common/mod.rs"]
mod common;

mod goalie;
mod goalie_oracle;
mod npc_games;
