//! PAPPO (seed 000 eq. 5): one integrated objective over both policies,
//! `L = −min(r^d r^c A, clip(r^d) A, clip(r^c) A)` as printed ([`policy_loss`],
//! `pappo_clip = "printed"`), and the factored form the trainer uses by default
//! ([`policy_loss_factored`]).
//! The gradient is that of the selected term: the joint term moves both log-probs; a clip term
//! moves only its own policy, and only while its ratio is inside [1 − ε, 1 + ε].
//!
//! # Why eq. 5 as printed barely learns (inherent, not a bug in this code)
//! Write u = Δ log π^d(a^d|s) and v = Δ log π^c(a^c|a^d, s) for one sample. At the start of every
//! update (u = v = 0) the objective is, to first order, `A · min(u + v, u, v)` for A > 0 and
//! `A · max(u + v, u, v)` for A < 0: the clip terms `clip(r^d) A` and `clip(r^c) A` hold the *other*
//! policy's ratio at its old value 1, so they cap each policy's gain at what the other policy
//! delivers on the same sample. A step that moves one policy alone can only lower it
//! (v = 0 gives `−|A|·max(−u, 0)` or `−|A|·max(u, 0)`), and a joint step gains only
//! `min(u, v)` where PPO and H-PPO gain `u + v`, and only on samples where the two separate
//! networks happen to move the same way. The old policy is therefore close to a local maximum of
//! the surrogate. Measured on `empty-goal`, seed 0, first 75 updates (`metrics.csv`, columns
//! `policy_loss`, `approx_kl`, `entropy`): eq. 5 mean policy loss +3e-4 (the surrogate ends each
//! update *below* its starting value) against −1.2e-2 for the factored form and −1.0e-2 for H-PPO;
//! approx-KL 7.8e-6 against 6.4e-3 and 5.6e-3; entropy still at its initial 2.31 after 150k steps
//! against 0.88 and 0.95. What moves the networks is the entropy bonus and L2, which is why the
//! consecutive-minibatch gradient cosine (`cos_d`, `cos_c`) is *higher* for eq. 5 (0.19–0.23)
//! than for the others (≈ 0.0–0.03).
//!
//! [`policy_loss_factored`] keeps the other ratio inside each clip term; inside the trust region
//! it is the joint PPO surrogate `r^d r^c A`, which is what "update both policies with the whole
//! advantage estimator" needs. It is the default (`pappo_clip = "factored"`), so `--algo pappo`
//! learns: over 5 agents on `empty-goal` at 1M steps it evaluated at 0.9914 ± 0.0066 against eq. 5's
//! 0.2970 ± 0.2227 (README, "Results next to the paper"). Eq. 5 as printed stays available as
//! `pappo_clip = "printed"` (the older spelling `"eq5"` is still read), for the finding above.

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

/// The factored variant (`pappo_clip = "factored"`, the default): each clip keeps the other policy's ratio,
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
