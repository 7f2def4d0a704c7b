//! HA-PPO (seed 000 eqs. 9–14): the hierarchical advantage. The discrete policy is updated with
//! the GAE advantage `Â_t` (baseline V(s)); the parameter policy with
//! `Â^c_t = Â_t + V(s_t) − Q^d(s_t, a^d_t)` (eq. 10: the same λ-return, baseline Q^d), and the
//! extra head Q^d(s, a^d) (on the value network) is fitted to the λ-return with weight c2 (eq. 13).

use crate::learn::ppo::clipped_surrogate;

/// `Â^c = Â + V(s) − Q^d(s, a^d)`, elementwise.
pub fn param_advantages(adv: &[f32], values: &[f32], qd: &[f32]) -> Vec<f32> {
    adv.iter()
        .zip(values)
        .zip(qd)
        .map(|((a, v), q)| a + v - q)
        .collect()
}

/// Per-sample policy loss: `(loss, dL/dlog π^d, dL/dlog π^c)` with the two advantages.
pub fn policy_loss(ratio_d: f32, ratio_c: f32, adv: f32, adv_c: f32, eps: f32) -> (f32, f32, f32) {
    let (ld, gd) = clipped_surrogate(ratio_d, adv, eps);
    let (lc, gc) = clipped_surrogate(ratio_c, adv_c, eps);
    (ld + lc, gd, gc)
}
