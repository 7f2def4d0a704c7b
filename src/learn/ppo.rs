//! PPO core shared by the four algorithms, and `ppo` itself on the parameterized space.
//!
//! Plain `ppo` treats the parameterized action as one joint action: its ratio is
//! `r = r^d · r^c = exp(Δ log π^d + Δ log π^c)` and the objective is the clipped surrogate
//! `L = −min(r·A, clip(r, 1 − ε, 1 + ε)·A)` (Schulman et al. 2017), with one advantage.
//!
//! Every function returns the loss of one sample and its derivative with respect to the log-probs
//! (the trainer backpropagates those through the distribution, see `dist.rs`).

use serde::{Deserialize, Serialize};

/// The clipped surrogate `−min(r·A, clip(r, 1−ε, 1+ε)·A)` and its derivative with respect to
/// `log r` (`−r·A` on the unclipped branch, 0 where the clip is active).
pub fn clipped_surrogate(ratio: f32, adv: f32, eps: f32) -> (f32, f32) {
    let unclipped = ratio * adv;
    let clipped = ratio.clamp(1.0 - eps, 1.0 + eps) * adv;
    if unclipped <= clipped {
        (-unclipped, -unclipped)
    } else {
        (-clipped, 0.0)
    }
}

/// Per-sample policy loss: `(loss, dL/dlog π^d, dL/dlog π^c)`.
pub fn policy_loss(ratio_d: f32, ratio_c: f32, adv: f32, eps: f32) -> (f32, f32, f32) {
    let (l, g) = clipped_surrogate(ratio_d * ratio_c, adv, eps);
    (l, g, g)
}

/// How the value function is fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ValueLoss {
    /// ½(V − R)².
    Mse,
    /// ½ max((V − R)², (V_old + clip(V − V_old, ±ε) − R)²) (baselines' value clipping).
    Clipped,
    /// Huber with δ = 1.
    Huber,
}

/// Per-sample value loss and dL/dV.
pub fn value_loss(kind: ValueLoss, v: f32, v_old: f32, ret: f32, eps: f32) -> (f32, f32) {
    match kind {
        ValueLoss::Mse => {
            let d = v - ret;
            (0.5 * d * d, d)
        }
        ValueLoss::Huber => {
            let d = v - ret;
            if d.abs() <= 1.0 {
                (0.5 * d * d, d)
            } else {
                (d.abs() - 0.5, d.signum())
            }
        }
        ValueLoss::Clipped => {
            let d = v - ret;
            let vc = v_old + (v - v_old).clamp(-eps, eps);
            let dc = vc - ret;
            if d * d >= dc * dc {
                (0.5 * d * d, d)
            } else if (v - v_old).abs() < eps {
                (0.5 * dc * dc, dc)
            } else {
                (0.5 * dc * dc, 0.0)
            }
        }
    }
}
