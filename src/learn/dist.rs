//! The parameterized action distribution: a softmax over the discrete actions and, per parameter
//! slot, a Gaussian with mean `tanh(m)` and standard deviation `softplus(s) + MIN_STD`
//! (seed 000: tanh mean, softplus std). The continuous log-prob of a parameterized action
//! `(k, x)` sums only over the slots of choice `k`; the entropy sums the discrete entropy and the
//! Gaussian entropies of choice `k`'s slots.
//!
//! Gradients are written out by hand (the formulas are in each function's comment).

use crate::learn::nn::gaussian;
use crate::seed::Rng;

/// Floor of the Gaussian standard deviation.
pub const MIN_STD: f32 = 1e-3;
const LN_2PI: f32 = 1.837_877_1;

/// log(1 + eˣ), stable.
pub fn softplus(x: f32) -> f32 {
    if x > 20.0 { x } else { x.exp().ln_1p() }
}

/// 1 / (1 + e⁻ˣ).
pub fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// log-softmax of `z`.
pub fn log_softmax(z: &[f32]) -> Vec<f32> {
    let m = z.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let lse = m + z.iter().map(|v| (v - m).exp()).sum::<f32>().ln();
    z.iter().map(|v| v - lse).collect()
}

/// One state's distribution: `logits` `[K]`, `head` `[2P]` (P mean pre-activations, then P std
/// pre-activations), `slots[k]` the flat parameter slots of choice k.
#[derive(Clone, Copy, Debug)]
pub struct ParamDist<'a> {
    /// Discrete logits.
    pub logits: &'a [f32],
    /// Parameter head output.
    pub head: &'a [f32],
    /// Slots of each discrete choice.
    pub slots: &'a [Vec<usize>],
}

/// The per-sample derivatives of a loss with respect to the distribution's log-probs and entropy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coefs {
    /// dLoss / d log π^d(a_d|s).
    pub logp_d: f32,
    /// dLoss / d log π^c(a_c|a_d, s).
    pub logp_c: f32,
    /// dLoss / d H^d.
    pub ent_d: f32,
    /// dLoss / d H^c.
    pub ent_c: f32,
}

impl ParamDist<'_> {
    fn p(&self) -> usize {
        self.head.len() / 2
    }

    /// Mean of slot i.
    pub fn mean(&self, i: usize) -> f32 {
        self.head[i].tanh()
    }

    /// Standard deviation of slot i.
    pub fn std(&self, i: usize) -> f32 {
        softplus(self.head[self.p() + i]) + MIN_STD
    }

    /// Samples `(k, x)`; `x` has every slot filled (only choice k's matter).
    pub fn sample(&self, rng: &mut Rng) -> (usize, Vec<f32>) {
        let lp = log_softmax(self.logits);
        let u = rng.next_f64() as f32;
        let mut acc = 0.0;
        let mut k = lp.len() - 1;
        for (j, l) in lp.iter().enumerate() {
            acc += l.exp();
            if u < acc {
                k = j;
                break;
            }
        }
        let x = (0..self.p())
            .map(|i| self.mean(i) + self.std(i) * gaussian(rng) as f32)
            .collect();
        (k, x)
    }

    /// The most probable choice with its mean parameters.
    pub fn mode(&self) -> (usize, Vec<f32>) {
        let mut k = 0;
        for j in 1..self.logits.len() {
            if self.logits[j] > self.logits[k] {
                k = j;
            }
        }
        (k, (0..self.p()).map(|i| self.mean(i)).collect())
    }

    /// log π^d(k|s).
    pub fn logp_d(&self, k: usize) -> f32 {
        log_softmax(self.logits)[k]
    }

    /// log π^c(x|k, s) = Σ_{i ∈ slots(k)} −½((x_i − μ_i)/σ_i)² − ln σ_i − ½ ln 2π.
    pub fn logp_c(&self, k: usize, x: &[f32]) -> f32 {
        self.slots[k]
            .iter()
            .map(|&i| {
                let (m, s) = (self.mean(i), self.std(i));
                let z = (x[i] - m) / s;
                -0.5 * z * z - s.ln() - 0.5 * LN_2PI
            })
            .sum()
    }

    /// H^d = −Σ p ln p.
    pub fn entropy_d(&self) -> f32 {
        log_softmax(self.logits).iter().map(|l| -l.exp() * l).sum()
    }

    /// H^c of choice k = Σ_{i ∈ slots(k)} ln σ_i + ½ ln(2πe).
    pub fn entropy_c(&self, k: usize) -> f32 {
        self.slots[k]
            .iter()
            .map(|&i| self.std(i).ln() + 0.5 * (LN_2PI + 1.0))
            .sum()
    }

    /// dLoss/dlogits: `c.logp_d · (onehot_k − p) + c.ent_d · (−p_j (ln p_j + H))`.
    pub fn grad_logits(&self, k: usize, c: &Coefs, out: &mut [f32]) {
        let lp = log_softmax(self.logits);
        let h: f32 = lp.iter().map(|l| -l.exp() * l).sum();
        for (j, o) in out.iter_mut().enumerate() {
            let p = lp[j].exp();
            let onehot = if j == k { 1.0 } else { 0.0 };
            *o = c.logp_d * (onehot - p) + c.ent_d * (-p * (lp[j] + h));
        }
    }

    /// dLoss/dhead over choice k's slots (0 elsewhere), with μ = tanh(m), σ = softplus(s) + floor:
    /// d logp/dμ = (x − μ)/σ², d logp/dσ = (x − μ)²/σ³ − 1/σ, dH/dσ = 1/σ,
    /// dμ/dm = 1 − μ², dσ/ds = sigmoid(s).
    pub fn grad_head(&self, k: usize, x: &[f32], c: &Coefs, out: &mut [f32]) {
        let p = self.p();
        out.fill(0.0);
        for &i in &self.slots[k] {
            let (m, s) = (self.mean(i), self.std(i));
            let d = x[i] - m;
            let dmu = c.logp_c * d / (s * s);
            let dsd = c.logp_c * (d * d / (s * s * s) - 1.0 / s) + c.ent_c / s;
            out[i] = dmu * (1.0 - m * m);
            out[p + i] = dsd * sigmoid(self.head[p + i]);
        }
    }
}
