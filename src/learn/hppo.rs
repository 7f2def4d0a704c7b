//! H-PPO (Fan et al. 2019, as seed 000 describes it): the discrete and the parameter policies are
//! updated by separate clipped objectives that share one advantage,
//! `L = −min(r^d A, clip(r^d) A) − min(r^c A, clip(r^c) A)`.

use crate::learn::ppo::clipped_surrogate;

/// Per-sample policy loss: `(loss, dL/dlog π^d, dL/dlog π^c)`.
pub fn policy_loss(ratio_d: f32, ratio_c: f32, adv: f32, eps: f32) -> (f32, f32, f32) {
    let (ld, gd) = clipped_surrogate(ratio_d, adv, eps);
    let (lc, gc) = clipped_surrogate(ratio_c, adv, eps);
    (ld + lc, gd, gc)
}
