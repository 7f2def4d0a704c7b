//! PAPPO (seed 000 eq. 5): one integrated objective over both policies,
//! `L = −min(r^d r^c A, clip(r^d) A, clip(r^c) A)`.
//! The gradient is that of the selected term: the joint term moves both log-probs; a clip term
//! moves only its own policy, and only while its ratio is inside [1 − ε, 1 + ε].
//!
//! Observed here (fast preset, 1v0): taken literally, the three-way min acts as a penalty on any
//! mismatch between r^d and r^c (for A > 0 it scores min(r^d, r^c), for A < 0 max(r^d, r^c)), so the
//! mean surrogate becomes slightly *positive* after the first minibatch and the policies barely move
//! (approx-KL ≈ 2e-4 in the first update against ≈ 1e-2 for H-PPO from the same start, falling to
//! ≈ 4e-6 by the third). The paper's 0.9947 came with 5M steps; here PAPPO does not reach 0.9 in 1M.

/// Per-sample policy loss: `(loss, dL/dlog π^d, dL/dlog π^c)`.
pub fn policy_loss(ratio_d: f32, ratio_c: f32, adv: f32, eps: f32) -> (f32, f32, f32) {
    let inside = |r: f32| r > 1.0 - eps && r < 1.0 + eps;
    let joint = ratio_d * ratio_c * adv;
    let td = ratio_d.clamp(1.0 - eps, 1.0 + eps) * adv;
    let tc = ratio_c.clamp(1.0 - eps, 1.0 + eps) * adv;
    if joint <= td && joint <= tc {
        (-joint, -joint, -joint)
    } else if td <= tc {
        (-td, if inside(ratio_d) { -td } else { 0.0 }, 0.0)
    } else {
        (-tc, 0.0, if inside(ratio_c) { -tc } else { 0.0 })
    }
}

/// The factored variant (`pappo_clip = "factored"`): each clip keeps the other policy's ratio,
/// `L = −min(r^d r^c A, clip(r^d) r^c A, r^d clip(r^c) A)`. Inside the trust region all three
/// terms are the joint term, so every sample moves both policies (as in H-PPO and PPO); a policy
/// whose ratio left [1 − ε, 1 + ε] on the improving side stops moving on that sample, as in PPO.
/// With r^c = 1 (r^d = 1) it is eq. 5's second (third) term.
pub fn policy_loss_factored(ratio_d: f32, ratio_c: f32, adv: f32, eps: f32) -> (f32, f32, f32) {
    let inside = |r: f32| r > 1.0 - eps && r < 1.0 + eps;
    let joint = ratio_d * ratio_c * adv;
    let td = ratio_d.clamp(1.0 - eps, 1.0 + eps) * ratio_c * adv;
    let tc = ratio_d * ratio_c.clamp(1.0 - eps, 1.0 + eps) * adv;
    if joint <= td && joint <= tc {
        (-joint, -joint, -joint)
    } else if td <= tc {
        (-td, if inside(ratio_d) { -td } else { 0.0 }, -td)
    } else {
        (-tc, -tc, if inside(ratio_c) { -tc } else { 0.0 })
    }
}
