//! Generalised advantage estimation over a `[T][B]` rollout.
//!
//! At step `t` of env `b`, with `done = terminated || truncated` (the episode ended at this
//! step; the next stored observation belongs to a new episode):
//!
//! | case | next value | carried advantage |
//! |---|---|---|
//! | running | `V(s_{t+1})` (`values[t+1]`, or `last_values` after the last step) | `A_{t+1}` |
//! | terminated | 0 | 0 |
//! | truncated | `V(final_obs)` (`final_values[t]`) | 0 |
//!
//! `δ_t = r_t + γ·next − V(s_t)`, `A_t = δ_t + γλ·carried`, `R_t = A_t + V(s_t)`.

/// Inputs of [`compute_gae`], all `[T][B]` flat (index `t * b + env`), except `last_values` `[B]`.
#[derive(Clone, Copy, Debug)]
pub struct GaeInput<'a> {
    /// Steps.
    pub t: usize,
    /// Envs.
    pub b: usize,
    /// Rewards.
    pub rewards: &'a [f32],
    /// V(s_t).
    pub values: &'a [f32],
    /// Terminal flags.
    pub terminated: &'a [bool],
    /// Truncation flags.
    pub truncated: &'a [bool],
    /// V(final_obs) at truncated steps.
    pub final_values: &'a [f32],
    /// V of the observation after the last step, per env.
    pub last_values: &'a [f32],
}

/// Returns `(advantages, returns)`, both `[T][B]`.
pub fn compute_gae(x: &GaeInput<'_>, gamma: f32, lambda: f32) -> (Vec<f32>, Vec<f32>) {
    let n = x.t * x.b;
    let mut adv = vec![0.0f32; n];
    for e in 0..x.b {
        let mut carried = 0.0f32;
        let mut next_value = x.last_values[e];
        for t in (0..x.t).rev() {
            let i = t * x.b + e;
            let (nv, ca) = if x.terminated[i] {
                (0.0, 0.0)
            } else if x.truncated[i] {
                (x.final_values[i], 0.0)
            } else {
                (next_value, carried)
            };
            let delta = x.rewards[i] + gamma * nv - x.values[i];
            carried = delta + gamma * lambda * ca;
            adv[i] = carried;
            next_value = x.values[i];
        }
    }
    let ret = adv.iter().zip(x.values).map(|(a, v)| a + v).collect();
    (adv, ret)
}
