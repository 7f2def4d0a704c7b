//! Stage 7 of the server cycle: stamina (rcssserver's `Player::updateStamina`), and the full
//! recovery the HFO referee gives every player at a trial's start.
//!
//! # How it works
//! Below the recovery threshold recovery decays, below the effort threshold effort decays, above
//! the effort-increase threshold effort recovers; stamina is regained from the capacity at
//! `recovery × stamina_inc_max`.

use crate::sim::config::SimConfig;
use crate::sim::state::PlayerState;
/// `updateStamina` (15.2.2, v13+ capacity model, `player.cpp:2409-2483`).
pub(super) fn update_stamina(p: &mut PlayerState, cfg: &SimConfig) {
    let s = &cfg.stamina;
    let ty = &cfg.player_types[p.player_type];
    if p.stamina <= s.recover_dec_thr * s.stamina_max && p.recovery > s.recover_min {
        p.recovery = (p.recovery - s.recover_dec).max(s.recover_min);
    }
    if p.stamina <= s.effort_dec_thr * s.stamina_max && p.effort > ty.effort_min {
        p.effort = (p.effort - s.effort_dec).max(ty.effort_min);
    }
    if p.stamina >= s.effort_inc_thr * s.stamina_max && p.effort < ty.effort_max {
        p.effort = (p.effort + s.effort_inc).min(ty.effort_max);
    }
    let mut inc = (p.recovery * ty.stamina_inc_max).min(s.stamina_max - p.stamina);
    if s.stamina_capacity >= 0.0 {
        inc = inc.min(p.capacity);
    }
    p.stamina = (p.stamina + inc).min(s.stamina_max);
    if s.stamina_capacity >= 0.0 {
        p.capacity = (p.capacity - inc).max(0.0);
    }
}

/// Restores stamina, effort, recovery and capacity in full (`recoverAll`).
pub(crate) fn recover_all(p: &mut PlayerState, cfg: &SimConfig) {
    p.stamina = cfg.stamina.stamina_max;
    p.effort = cfg.player_types[p.player_type].effort_max;
    p.recovery = cfg.stamina.recover_init;
    p.capacity = cfg.stamina.stamina_capacity;
}
