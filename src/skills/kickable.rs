//! The one definition of "kickable": librcsc's full-state `isKickable`.
//!
//! # How it works
//! librcsc keeps a safety buffer of 0.055 m inside the server's kickable area
//! (`player_size + ball_size + kickable_margin`, rcssserver's test is `dist <= kickable_area`):
//! a full-state player only counts the ball as kickable within `kickable_area − 0.055`. HFO's
//! low-level `kickable` feature, the `hfo` actions' "kick only when kickable" gate and every scripted
//! player use this one test ([`is_kickable`], [`ball_kickable`]) and this one radius
//! ([`kickable_radius`]); only the server itself (`sim`) tests its own, unbuffered area.

use super::*;

/// librcsc's safety buffer on the kickable area for a full-state player (kickable_area − 0.055).
pub const KICKABLE_BUFFER: f64 = 0.055;
/// The radius within which a full-state librcsc player counts the ball as kickable:
/// `kickable_area − KICKABLE_BUFFER` (1.03 m for the default type).
#[inline]
pub fn kickable_radius(cfg: &SimConfig, ty: &PlayerType) -> f64 {
    cfg.kickable_area(ty) - KICKABLE_BUFFER
}

/// librcsc's `isKickable` for a full-state player: the ball centre strictly within
/// [`kickable_radius`] of the player's centre — stricter than the server's own test (§3.4 of
/// `hfo.md`). A player type index out of range falls back to the default type.
#[inline]
pub fn ball_kickable(player: &PlayerState, ball: Vec2, cfg: &SimConfig) -> bool {
    player.pos.distance(ball) < kickable_radius(cfg, ptype(cfg, player))
}

/// [`ball_kickable`] for player `me` of `state` and the match ball.
#[inline]
pub fn is_kickable(b: Body<'_>) -> bool {
    let Body { state, cfg, me } = b;
    ball_kickable(&state.players[me], state.ball.pos, cfg)
}
