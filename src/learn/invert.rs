//! Inverting gradients (Hausknecht & Stone 2016, "Deep reinforcement learning in parameterized
//! action space", §4.3.3): keeping an actor's unbounded outputs inside their bounds.
//!
//! # How it works
//! The actor's output layer is linear, so nothing stops a parameter from leaving its range
//! [low, high]. Instead of squashing (tanh, whose gradient vanishes at the edges) or zeroing the
//! gradient outside the range, each gradient entry g of the critic's ∂Q/∂p (the ascent
//! direction) is scaled by how much room is left in the direction it points:
//! `g · (high − p) / (high − low)` if g increases p, `g · (p − low) / (high − low)` if it
//! decreases p. Near a bound the push outwards fades to 0, and past a bound it reverses sign
//! (the factor is negative), pulling the parameter back in. The same rule is used by the
//! MP-DQN authors' parameter networks.

/// Scales the ascent gradients `grad` (∂Q/∂p, one per parameter) in place for parameters `p`
/// bounded by `[low, high]` (`high > low`).
pub fn invert_gradients(grad: &mut [f32], p: &[f32], low: f32, high: f32) {
    let width = high - low;
    for (g, &v) in grad.iter_mut().zip(p) {
        let room = if *g > 0.0 { high - v } else { v - low };
        *g *= room / width;
    }
}
