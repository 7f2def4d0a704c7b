//! Exploration for the off-policy learners: schedules, ε-greedy choice, and action noise.
//!
//! # How it works
//! - [`LinearSchedule`]: a value moving linearly from `start` to `end` over `steps` env steps,
//!   then held at `end` (DQN's ε annealing, 1.0 → 0.01 in the RL reports; SB3's
//!   `get_linear_fn`).
//! - [`epsilon_greedy`]: with probability ε a uniformly random index, else the arg-max (ties go
//!   to the lowest index, so the choice is deterministic for a given RNG stream).
//! - [`OrnsteinUhlenbeck`] and [`gaussian_noise`]: temporally correlated and white action
//!   noise for deterministic actor–critic learners (DDPG's OU process with θ, σ and dt;
//!   TD3's Gaussian exploration). All draws come from the caller's [`Rng`] stream.

use serde::{Deserialize, Serialize};

use crate::learn::nn::gaussian;
use crate::seed::Rng;

/// A linear schedule `start → end` over `steps`, constant afterwards.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearSchedule {
    /// Value at step 0.
    pub start: f64,
    /// Value from step `steps` on.
    pub end: f64,
    /// Length of the ramp (0 = always `end`).
    pub steps: u64,
}

impl LinearSchedule {
    /// The value at step `t`.
    pub fn value(&self, t: u64) -> f64 {
        if self.steps == 0 || t >= self.steps {
            return self.end;
        }
        let f = t as f64 / self.steps as f64;
        self.start + f * (self.end - self.start)
    }
}

/// The index of the largest value (the first of equal ones; NaN never wins). An empty slice
/// gives 0.
pub fn argmax(v: &[f32]) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate() {
        if x > v[best] || v[best].is_nan() {
            best = i;
        }
    }
    best
}

/// ε-greedy: a uniform index with probability `eps`, else [`argmax`] of `q`.
pub fn epsilon_greedy(q: &[f32], eps: f64, rng: &mut Rng) -> usize {
    if !q.is_empty() && rng.next_f64() < eps {
        rng.below(q.len() as u64) as usize
    } else {
        argmax(q)
    }
}

/// Adds N(0, σ²) to every entry of `a`.
pub fn gaussian_noise(a: &mut [f32], sigma: f64, rng: &mut Rng) {
    for v in a {
        *v += (sigma * gaussian(rng)) as f32;
    }
}

/// An Ornstein–Uhlenbeck process per action dimension:
/// `x ← x + θ (μ − x) dt + σ √dt N(0, 1)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrnsteinUhlenbeck {
    /// Mean reversion rate θ.
    pub theta: f64,
    /// Noise scale σ.
    pub sigma: f64,
    /// Long-run mean μ.
    pub mu: f64,
    /// Time step.
    pub dt: f64,
    /// Current state, one value per action dimension.
    pub state: Vec<f64>,
}

impl OrnsteinUhlenbeck {
    /// A process of `dim` dimensions starting at μ.
    pub fn new(dim: usize, theta: f64, sigma: f64, mu: f64, dt: f64) -> OrnsteinUhlenbeck {
        OrnsteinUhlenbeck {
            theta,
            sigma,
            mu,
            dt,
            state: vec![mu; dim],
        }
    }

    /// Restarts at μ (episode start).
    pub fn reset(&mut self) {
        let mu = self.mu;
        self.state.iter_mut().for_each(|x| *x = mu);
    }

    /// Advances one step and returns the new state.
    pub fn sample(&mut self, rng: &mut Rng) -> &[f64] {
        let (th, sg, mu, dt) = (self.theta, self.sigma, self.mu, self.dt);
        for x in &mut self.state {
            *x += th * (mu - *x) * dt + sg * dt.sqrt() * gaussian(rng);
        }
        &self.state
    }
}
