//! The off-policy learners' experience replay: a uniform ring buffer of transitions, and the
//! n-step return accumulator that feeds it.
//!
//! # How it works
//! [`ReplayBuffer`] keeps `capacity` transitions in flat column arrays (observation, discrete
//! action, continuous action vector, reward, discount, next observation); when full, the oldest
//! is overwritten (a ring, as DQN's replay memory, Mnih et al. 2015). [`ReplayBuffer::sample`]
//! draws a minibatch of indices uniformly *with replacement* from the stored transitions (as
//! SB3's `ReplayBuffer.sample` and cleanrl's buffers do) and gathers their rows into a
//! [`Sample`], reusing its allocations.
//!
//! Each transition stores its own **discount**: the factor of the bootstrap term in the
//! learner's target `r + discount · V(next)`. A one-step transition of a non-terminal step has
//! discount γ, a terminal one 0. An episode cut by the time limit (truncated, not terminated)
//! keeps γ and the *final* observation as `next`, so it is bootstrapped, not treated as a
//! terminal state. With n-step returns ([`NStep`], the mechanism of Rainbow's multi-step
//! targets) a transition holds `r_t + γ r_{t+1} + … + γ^{k−1} r_{t+k−1}`, the observation k
//! steps later and the discount γ^k (0 when the episode terminated within the k steps), so the
//! learner's target formula does not change with n.
//!
//! The buffer stores what it is given (raw observations, if the learner normalises at sample
//! time). Capacity and widths are checked at construction; pushing a row of the wrong width is
//! an error, never a panic.

use std::collections::VecDeque;

use crate::seed::Rng;

/// One transition to store (borrowed rows).
#[derive(Clone, Copy, Debug)]
pub struct Transition<'a> {
    /// Observation `s_t`.
    pub obs: &'a [f32],
    /// Discrete action index (0 for purely continuous learners).
    pub act_d: usize,
    /// Continuous action vector (empty for purely discrete learners).
    pub act_c: &'a [f32],
    /// The (n-step discounted) reward.
    pub reward: f32,
    /// Factor of the bootstrap term: γ^k, or 0 if the episode terminated.
    pub discount: f32,
    /// Observation after the step(s) (the final observation of a truncated episode).
    pub next_obs: &'a [f32],
}

/// A minibatch gathered from the buffer (row-major `[n][width]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sample {
    /// Rows.
    pub n: usize,
    /// Buffer indices of the rows (for diagnostics and tests).
    pub idx: Vec<usize>,
    /// Observations `[n][obs_dim]`.
    pub obs: Vec<f32>,
    /// Discrete actions.
    pub act_d: Vec<usize>,
    /// Continuous actions `[n][act_dim]`.
    pub act_c: Vec<f32>,
    /// Rewards.
    pub reward: Vec<f32>,
    /// Discounts of the bootstrap term.
    pub discount: Vec<f32>,
    /// Next observations `[n][obs_dim]`.
    pub next_obs: Vec<f32>,
}

/// A uniform experience-replay ring buffer.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayBuffer {
    capacity: usize,
    obs_dim: usize,
    act_dim: usize,
    obs: Vec<f32>,
    next_obs: Vec<f32>,
    act_d: Vec<u32>,
    act_c: Vec<f32>,
    reward: Vec<f32>,
    discount: Vec<f32>,
    len: usize,
    head: usize,
    pushed: u64,
}

impl ReplayBuffer {
    /// An empty buffer of `capacity` transitions with observations of `obs_dim` and continuous
    /// actions of `act_dim` values (0 for a purely discrete learner). Memory is allocated as the
    /// buffer fills.
    pub fn new(capacity: usize, obs_dim: usize, act_dim: usize) -> Result<ReplayBuffer, String> {
        if capacity == 0 {
            return Err("replay capacity must be at least 1".into());
        }
        if obs_dim == 0 {
            return Err("replay observation width must be at least 1".into());
        }
        Ok(ReplayBuffer {
            capacity,
            obs_dim,
            act_dim,
            obs: Vec::new(),
            next_obs: Vec::new(),
            act_d: Vec::new(),
            act_c: Vec::new(),
            reward: Vec::new(),
            discount: Vec::new(),
            len: 0,
            head: 0,
            pushed: 0,
        })
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True before the first push.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Transitions pushed over the buffer's life (stored or since overwritten).
    pub fn pushed(&self) -> u64 {
        self.pushed
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Continuous action width.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Stores `t`, overwriting the oldest transition when full.
    pub fn push(&mut self, t: &Transition<'_>) -> Result<(), String> {
        let (d, a) = (self.obs_dim, self.act_dim);
        if t.obs.len() != d || t.next_obs.len() != d || t.act_c.len() != a {
            return Err(format!(
                "transition widths obs {} / next {} / action {} do not match the buffer's {d} / {d} / {a}",
                t.obs.len(),
                t.next_obs.len(),
                t.act_c.len()
            ));
        }
        if !(t.reward.is_finite() && t.discount.is_finite()) {
            return Err(format!(
                "transition reward {} / discount {} must be finite",
                t.reward, t.discount
            ));
        }
        let i = self.head;
        if self.len < self.capacity {
            // Still filling: append.
            self.obs.extend_from_slice(t.obs);
            self.next_obs.extend_from_slice(t.next_obs);
            self.act_c.extend_from_slice(t.act_c);
            self.act_d.push(t.act_d as u32);
            self.reward.push(t.reward);
            self.discount.push(t.discount);
            self.len += 1;
        } else {
            self.obs[i * d..(i + 1) * d].copy_from_slice(t.obs);
            self.next_obs[i * d..(i + 1) * d].copy_from_slice(t.next_obs);
            self.act_c[i * a..(i + 1) * a].copy_from_slice(t.act_c);
            self.act_d[i] = t.act_d as u32;
            self.reward[i] = t.reward;
            self.discount[i] = t.discount;
        }
        self.head = (i + 1) % self.capacity;
        self.pushed += 1;
        Ok(())
    }

    /// Draws `n` indices uniformly with replacement and gathers their rows into `out`. An empty
    /// buffer is an error.
    pub fn sample(&self, n: usize, rng: &mut Rng, out: &mut Sample) -> Result<(), String> {
        if self.len == 0 {
            return Err("cannot sample from an empty replay buffer".into());
        }
        out.idx.clear();
        out.idx
            .extend((0..n).map(|_| rng.below(self.len as u64) as usize));
        let idx = std::mem::take(&mut out.idx);
        self.gather(&idx, out);
        out.idx = idx;
        Ok(())
    }

    /// Gathers the rows `idx` (each `< len`) into `out`.
    pub fn gather(&self, idx: &[usize], out: &mut Sample) {
        let (d, a) = (self.obs_dim, self.act_dim);
        out.n = idx.len();
        out.obs.clear();
        out.next_obs.clear();
        out.act_c.clear();
        out.act_d.clear();
        out.reward.clear();
        out.discount.clear();
        for &i in idx {
            out.obs.extend_from_slice(&self.obs[i * d..(i + 1) * d]);
            out.next_obs
                .extend_from_slice(&self.next_obs[i * d..(i + 1) * d]);
            out.act_c.extend_from_slice(&self.act_c[i * a..(i + 1) * a]);
            out.act_d.push(self.act_d[i] as usize);
            out.reward.push(self.reward[i]);
            out.discount.push(self.discount[i]);
        }
        if out.idx.as_slice() != idx {
            out.idx.clear();
            out.idx.extend_from_slice(idx);
        }
    }
}

/// One pending step of an [`NStep`] queue.
#[derive(Clone, Debug)]
struct Pending {
    obs: Vec<f32>,
    act_d: usize,
    act_c: Vec<f32>,
    reward: f32,
}

/// The n-step return accumulator of one env: steps go in, n-step transitions come out
/// (see the module doc). `n = 1` gives ordinary one-step transitions.
#[derive(Clone, Debug)]
pub struct NStep {
    n: usize,
    gamma: f32,
    queue: VecDeque<Pending>,
}

impl NStep {
    /// An accumulator of `n ≥ 1` steps with discount `gamma`.
    pub fn new(n: usize, gamma: f32) -> Result<NStep, String> {
        if n == 0 {
            return Err("n-step length must be at least 1".into());
        }
        if !(0.0..=1.0).contains(&gamma) {
            return Err(format!("gamma must be in [0, 1], got {gamma}"));
        }
        Ok(NStep {
            n,
            gamma,
            queue: VecDeque::with_capacity(n),
        })
    }

    /// Steps waiting for their n-step return.
    pub fn pending(&self) -> usize {
        self.queue.len()
    }

    /// Forgets the pending steps (e.g. when the env is reset from outside).
    pub fn clear(&mut self) {
        self.queue.clear();
    }

    /// Adds the step `(obs, action, reward) → next_obs`; `terminated` (a terminal state: no
    /// bootstrap) or `truncated` (cut by the time limit: bootstrap from `next_obs`, the final
    /// observation) end the episode and flush every pending step. Each finished transition is
    /// passed to `emit` (oldest first).
    #[allow(clippy::too_many_arguments, reason = "one env step's fields")]
    pub fn push<E>(
        &mut self,
        obs: &[f32],
        act_d: usize,
        act_c: &[f32],
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
        truncated: bool,
        mut emit: impl FnMut(&Transition<'_>) -> Result<(), E>,
    ) -> Result<(), E> {
        self.queue.push_back(Pending {
            obs: obs.to_vec(),
            act_d,
            act_c: act_c.to_vec(),
            reward,
        });
        let done = terminated || truncated;
        if self.queue.len() < self.n && !done {
            return Ok(());
        }
        // Emit the front while the queue is full (not done) or at all (done).
        while let Some(front) = self.queue.front() {
            if !done && self.queue.len() < self.n {
                break;
            }
            let k = self.queue.len();
            let mut ret = 0f32;
            let mut g = 1f32;
            for p in &self.queue {
                ret += g * p.reward;
                g *= self.gamma;
            }
            // g = γ^k here.
            let discount = if terminated { 0.0 } else { g };
            debug_assert!(k <= self.n);
            emit(&Transition {
                obs: &front.obs,
                act_d: front.act_d,
                act_c: &front.act_c,
                reward: ret,
                discount,
                next_obs,
            })?;
            self.queue.pop_front();
            if !done {
                break;
            }
        }
        Ok(())
    }
}
