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

/// What one off-policy gradient update reports (means over its minibatch).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// TD loss of the Q network(s).
    pub q_loss: f64,
    /// Actor / parameter-network loss (0 for pure Q-learners).
    pub actor_loss: f64,
    /// Mean Q(s, a) of the minibatch's stored actions.
    pub q_mean: f64,
    /// Mean TD target.
    pub target_mean: f64,
    /// Global gradient norm of the Q network before clipping.
    pub grad_norm: f64,
}

/// The Q-learning loss of a minibatch with fixed targets `y`: the mean of `huber(q − y, κ)` (κ = 0:
/// ½ (q − y)²), and its derivative with respect to each `q` (already divided by the batch size).
pub fn td_loss(q: &[f32], y: &[f32], kappa: f32, dq: &mut Vec<f32>) -> f64 {
    let n = q.len().max(1) as f32;
    dq.clear();
    let mut loss = 0f64;
    for (&qi, &yi) in q.iter().zip(y) {
        let (l, d) = if kappa > 0.0 {
            huber(qi - yi, kappa)
        } else {
            half_square(qi - yi)
        };
        loss += l as f64;
        dq.push(d / n);
    }
    loss / n as f64
}
