//! The shared parts of the actor–critic learners: the replay buffer, Polyak averaging, the input
//! gradient of an [`Mlp`] (∂out/∂in, which `Mlp::backward` stops short of), the critic's
//! squared-error step and a scalar Adam.
//!
//! # How it works
//! * [`Replay`] is a ring of `capacity` transitions `(s, a, r, s', terminated)` in flat `f32`
//!   arrays; [`Replay::sample`] draws `batch` indices uniformly with replacement from the filled
//!   part (the mechanism of every DDPG-family implementation, e.g. SB3's `ReplayBuffer`).
//! * [`polyak`] moves every target parameter `θ' ← τ θ + (1 − τ) θ'` (τ = 1 copies).
//! * [`input_grad`] runs the chain rule of `Mlp::backward` through every layer, the first
//!   included, without touching the parameter gradients: it returns dLoss/dInput for a given
//!   dLoss/dOutput. The actor's update needs ∂Q/∂a this way: the critic's input is `[s, a]`.
//! * [`critic_step`]: forward `Q(s, a)`, the loss `mean (Q − y)²` and its gradient, one Adam step.

use serde::{Deserialize, Serialize};

use crate::learn::nn::{Adam, Cache, Grads, Mlp};
use crate::seed::Rng;

/// A uniform replay buffer.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Replay {
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Most transitions kept.
    pub capacity: usize,
    /// Next slot to write.
    pub head: usize,
    /// Transitions stored (≤ capacity).
    pub len: usize,
    obs: Vec<f32>,
    act: Vec<f32>,
    rew: Vec<f32>,
    next: Vec<f32>,
    done: Vec<f32>,
}

/// A sampled minibatch, row-major.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Batch {
    /// Rows.
    pub n: usize,
    /// `[n][obs_dim]`.
    pub obs: Vec<f32>,
    /// `[n][act_dim]`.
    pub act: Vec<f32>,
    /// `[n]`.
    pub rew: Vec<f32>,
    /// `[n][obs_dim]`.
    pub next: Vec<f32>,
    /// `[n]`: 1 when the episode terminated (no bootstrap), 0 otherwise (time-outs bootstrap).
    pub done: Vec<f32>,
}

impl Replay {
    /// An empty buffer.
    pub fn new(obs_dim: usize, act_dim: usize, capacity: usize) -> Replay {
        Replay {
            obs_dim,
            act_dim,
            capacity: capacity.max(1),
            ..Replay::default()
        }
    }

    /// Stores one transition (overwriting the oldest when full).
    pub fn push(&mut self, obs: &[f32], act: &[f32], rew: f32, next: &[f32], done: bool) {
        assert!(
            obs.len() == self.obs_dim && next.len() == self.obs_dim && act.len() == self.act_dim
        );
        let i = self.head;
        if self.len < self.capacity {
            self.obs.extend_from_slice(obs);
            self.act.extend_from_slice(act);
            self.rew.push(rew);
            self.next.extend_from_slice(next);
            self.done.push(f32::from(u8::from(done)));
            self.len += 1;
        } else {
            let (o, a) = (self.obs_dim, self.act_dim);
            self.obs[i * o..(i + 1) * o].copy_from_slice(obs);
            self.act[i * a..(i + 1) * a].copy_from_slice(act);
            self.rew[i] = rew;
            self.next[i * o..(i + 1) * o].copy_from_slice(next);
            self.done[i] = f32::from(u8::from(done));
        }
        self.head = (i + 1) % self.capacity;
    }

    /// `n` transitions drawn uniformly with replacement. Empty buffer: an empty batch.
    pub fn sample(&self, n: usize, rng: &mut Rng) -> Batch {
        let mut b = Batch::default();
        if self.len == 0 {
            return b;
        }
        let (o, a) = (self.obs_dim, self.act_dim);
        b.n = n;
        for _ in 0..n {
            let i = rng.below(self.len as u64) as usize;
            b.obs.extend_from_slice(&self.obs[i * o..(i + 1) * o]);
            b.act.extend_from_slice(&self.act[i * a..(i + 1) * a]);
            b.rew.push(self.rew[i]);
            b.next.extend_from_slice(&self.next[i * o..(i + 1) * o]);
            b.done.push(self.done[i]);
        }
        b
    }
}

/// `target ← τ·online + (1 − τ)·target`, parameter by parameter.
pub fn polyak(target: &mut Mlp, online: &Mlp, tau: f32) {
    for (t, o) in target.layers.iter_mut().zip(&online.layers) {
        for (tv, ov) in t.w.iter_mut().zip(&o.w).chain(t.b.iter_mut().zip(&o.b)) {
            *tv = tau * ov + (1.0 - tau) * *tv;
        }
    }
}

/// dLoss/dInput `[n][inp]` of the forward pass in `cache`, given dLoss/dOutput `dy` `[n][out]`
/// (ReLU after every layer but the last, as [`Mlp`]).
pub fn input_grad(net: &Mlp, cache: &Cache, dy: &[f32]) -> Vec<f32> {
    let n = cache.n;
    let mut d = dy.to_vec();
    for i in (0..net.layers.len()).rev() {
        let l = &net.layers[i];
        let mut dx = vec![0.0f32; n * l.inp];
        for r in 0..n {
            let drow = &d[r * l.out..(r + 1) * l.out];
            let xrow = &mut dx[r * l.inp..(r + 1) * l.inp];
            for (o, &g) in drow.iter().enumerate() {
                if g != 0.0 {
                    let wrow = &l.w[o * l.inp..(o + 1) * l.inp];
                    for (x, w) in xrow.iter_mut().zip(wrow) {
                        *x += g * w;
                    }
                }
            }
        }
        if i > 0 {
            // Through the ReLU of layer i − 1 (its output is this layer's input).
            for (v, a) in dx.iter_mut().zip(&cache.acts[i]) {
                if *a <= 0.0 {
                    *v = 0.0;
                }
            }
        }
        d = dx;
    }
    d
}

/// Rows `[s, a]` of the critic's input.
pub fn concat(obs: &[f32], act: &[f32], n: usize) -> Vec<f32> {
    let (o, a) = (obs.len() / n.max(1), act.len() / n.max(1));
    let mut x = Vec::with_capacity(n * (o + a));
    for r in 0..n {
        x.extend_from_slice(&obs[r * o..(r + 1) * o]);
        x.extend_from_slice(&act[r * a..(r + 1) * a]);
    }
    x
}

/// The gradient of `mean (q − y)²` with respect to `q` and the loss.
pub fn mse_grad(q: &[f32], y: &[f32]) -> (Vec<f32>, f64) {
    let n = q.len().max(1) as f32;
    let loss = q
        .iter()
        .zip(y)
        .map(|(a, b)| f64::from(a - b).powi(2))
        .sum::<f64>()
        / f64::from(n);
    (
        q.iter().zip(y).map(|(a, b)| 2.0 * (a - b) / n).collect(),
        loss,
    )
}

/// One squared-error step of critic `q` towards targets `y` on inputs `x` (`n` rows); returns the
/// loss before the step.
pub fn critic_step(q: &mut Mlp, adam: &mut Adam, x: &[f32], y: &[f32], n: usize, lr: f32) -> f64 {
    let mut c = Cache::default();
    q.forward(x, n, &mut c);
    let (dy, loss) = mse_grad(c.output(), y);
    let mut g = q.zero_grads();
    q.backward(&c, &dy, &mut g);
    adam.step(q, &g, lr);
    loss
}

/// The outputs of `net` on `n` rows.
pub fn forward(net: &Mlp, x: &[f32], n: usize) -> Vec<f32> {
    let mut c = Cache::default();
    net.forward(x, n, &mut c);
    c.output().to_vec()
}

/// Adam on one scalar (SAC's log-temperature).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ScalarAdam {
    m: f64,
    v: f64,
    t: u64,
}

impl ScalarAdam {
    /// Updates `x` along `g` with learning rate `lr` (β 0.9 / 0.999, ε 1e-8).
    pub fn step(&mut self, x: &mut f64, g: f64, lr: f64) {
        self.t += 1;
        self.m = 0.9 * self.m + 0.1 * g;
        self.v = 0.999 * self.v + 0.001 * g * g;
        let mh = self.m / (1.0 - 0.9f64.powi(self.t as i32));
        let vh = self.v / (1.0 - 0.999f64.powi(self.t as i32));
        *x -= lr * mh / (vh.sqrt() + 1e-8);
    }
}

/// The parameter gradient of `net` for dLoss/dOutput `dy` on the pass in `cache`.
pub fn param_grad(net: &Mlp, cache: &Cache, dy: &[f32]) -> Grads {
    let mut g = net.zero_grads();
    net.backward(cache, dy, &mut g);
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_input(net: &Mlp, x: &[f32], n: usize, w: &[f32]) -> Vec<f64> {
        // d/dx of Σ w·out, by central differences in f64 of the f32 net.
        let f = |x: &[f32]| -> f64 {
            forward(net, x, n)
                .iter()
                .zip(w)
                .map(|(a, b)| f64::from(*a) * f64::from(*b))
                .sum()
        };
        (0..x.len())
            .map(|i| {
                let h = 1e-2f32;
                let (mut p, mut m) = (x.to_vec(), x.to_vec());
                p[i] += h;
                m[i] -= h;
                (f(&p) - f(&m)) / (2.0 * f64::from(h))
            })
            .collect()
    }

    #[test]
    fn input_grad_matches_finite_differences() {
        let mut rng = Rng::from_key(7);
        let net = Mlp::new(&[5, 16, 16, 3], 1.0, &mut rng);
        let n = 4;
        let x: Vec<f32> = (0..n * 5).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
        let w: Vec<f32> = (0..n * 3).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
        let mut c = Cache::default();
        net.forward(&x, n, &mut c);
        let got = input_grad(&net, &c, &w);
        let want = fd_input(&net, &x, n, &w);
        for (g, f) in got.iter().zip(&want) {
            // ReLU kinks within h of an input make single entries differ; none here for this seed.
            assert!(
                (f64::from(*g) - f).abs() < 1e-3 * (1.0 + f.abs()),
                "{g} vs {f}"
            );
        }
    }

    #[test]
    fn polyak_moves_by_tau_and_tau_one_copies() {
        let mut rng = Rng::from_key(1);
        let a = Mlp::new(&[2, 3, 1], 1.0, &mut rng);
        let b = Mlp::new(&[2, 3, 1], 1.0, &mut rng);
        let mut t = b.clone();
        polyak(&mut t, &a, 0.25);
        for ((tl, al), bl) in t.layers.iter().zip(&a.layers).zip(&b.layers) {
            for ((tv, av), bv) in tl.w.iter().zip(&al.w).zip(&bl.w) {
                assert!((tv - (0.25 * av + 0.75 * bv)).abs() < 1e-7);
            }
        }
        polyak(&mut t, &a, 1.0);
        assert_eq!(t, a);
    }

    #[test]
    fn replay_wraps_and_samples_only_stored_rows() {
        let mut r = Replay::new(1, 1, 3);
        for k in 0..5 {
            let v = k as f32;
            r.push(&[v], &[-v], v, &[v + 0.5], k % 2 == 0);
        }
        assert_eq!((r.len, r.head), (3, 2));
        let mut rng = Rng::from_key(3);
        let b = r.sample(300, &mut rng);
        let mut seen = [0usize; 5];
        for i in 0..b.n {
            let v = b.obs[i];
            assert!((2.0..=4.0).contains(&v), "row {v} was overwritten");
            assert_eq!(b.act[i], -v);
            assert_eq!(b.next[i], v + 0.5);
            assert_eq!(
                b.done[i],
                if (v as usize).is_multiple_of(2) {
                    1.0
                } else {
                    0.0
                }
            );
            seen[v as usize] += 1;
        }
        // Uniform: each of the 3 rows ~100 of 300 (binomial sd ≈ 8.2; 40 is > 7 sd away).
        assert!(seen[2..].iter().all(|&c| c > 60 && c < 140), "{seen:?}");
        assert_eq!(Replay::new(1, 1, 4).sample(8, &mut rng).n, 0);
    }
}
