//! Temporal-difference pieces shared by the Q-learners: the Huber loss and its derivative.
//!
//! # How it works
//! The Huber loss of a TD error δ with threshold κ is `½ δ²` for |δ| ≤ κ and `κ (|δ| − ½ κ)`
//! beyond (PyTorch's `smooth_l1_loss` with β = κ = 1 is DQN's error clipping, Mnih et al. 2015):
//! quadratic near zero, linear in the tails, so one outlier target cannot blow up the gradient.
//! Its derivative is `clamp(δ, −κ, κ)`.

/// Huber loss of `delta` with threshold `kappa > 0`: `(loss, dloss/ddelta)`.
pub fn huber(delta: f32, kappa: f32) -> (f32, f32) {
    if delta.abs() <= kappa {
        (0.5 * delta * delta, delta)
    } else {
        (kappa * (delta.abs() - 0.5 * kappa), kappa * delta.signum())
    }
}

/// Mean-squared alternative: `(½ δ², δ)`.
pub fn half_square(delta: f32) -> (f32, f32) {
    (0.5 * delta * delta, delta)
}
