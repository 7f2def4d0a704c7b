//! The rollout buffer, laid out `[T][B]` (time-major, env-minor), with `terminated` and
//! `truncated` kept apart so that GAE can bootstrap on truncation.

/// One rollout of `t` steps of `b` envs. Index `(t, b)` is `t * b_len + b`.
#[derive(Clone, Debug, Default)]
pub struct RolloutBuffer {
    /// Steps per env.
    pub t: usize,
    /// Envs.
    pub b: usize,
    /// Observation width.
    pub obs_dim: usize,
    /// Parameter slots of the flat continuous action.
    pub param_dim: usize,
    /// Normalised observations `[T][B][obs_dim]` (the policy's inputs).
    pub obs: Vec<f32>,
    /// Discrete actions.
    pub act_d: Vec<usize>,
    /// Raw (unclamped) Gaussian samples `[T][B][param_dim]`.
    pub act_c: Vec<f32>,
    /// log π^d(a_d|s) at collection.
    pub logp_d: Vec<f32>,
    /// log π^c(a_c|a_d, s) at collection (over the chosen action's slots).
    pub logp_c: Vec<f32>,
    /// V(s) at collection.
    pub values: Vec<f32>,
    /// Q^d(s, a_d) at collection (HA-PPO; 0 otherwise).
    pub qd: Vec<f32>,
    /// Rewards.
    pub rewards: Vec<f32>,
    /// The episode ended in a terminal state at this step (no bootstrap).
    pub terminated: Vec<bool>,
    /// The episode was cut at this step (time limit): bootstrap from `final_values`.
    pub truncated: Vec<bool>,
    /// V(final_obs) for truncated steps (0 elsewhere).
    pub final_values: Vec<f32>,
}

impl RolloutBuffer {
    /// An empty buffer with room for `t × b` steps.
    pub fn new(t: usize, b: usize, obs_dim: usize, param_dim: usize) -> RolloutBuffer {
        let n = t * b;
        RolloutBuffer {
            t,
            b,
            obs_dim,
            param_dim,
            obs: vec![0.0; n * obs_dim],
            act_d: vec![0; n],
            act_c: vec![0.0; n * param_dim],
            logp_d: vec![0.0; n],
            logp_c: vec![0.0; n],
            values: vec![0.0; n],
            qd: vec![0.0; n],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            final_values: vec![0.0; n],
        }
    }

    /// Total steps `T × B`.
    pub fn len(&self) -> usize {
        self.t * self.b
    }

    /// True when `T × B = 0`.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flat index of `(t, b)`.
    pub fn idx(&self, t: usize, b: usize) -> usize {
        t * self.b + b
    }
}
