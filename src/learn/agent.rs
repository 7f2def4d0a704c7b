//! The learner's networks: a discrete policy π^d(a^d|s), a separate parameter policy
//! π^c(a^c|a^d, s) (no shared hidden layers, seed 000 Fig. 2), and a value network V(s) whose
//! output also carries the Q^d(s, ·) head for HA-PPO; plus the observation normaliser.

use serde::{Deserialize, Serialize};

use crate::agents::{Policy, PolicyInput};
use crate::hfo::Action;
use crate::hfo::spec::ActionSpec;
use crate::learn::Config;
use crate::learn::dist::{MIN_STD, ParamDist};
use crate::learn::nn::{Cache, Mlp};
use crate::learn::normalize::RunningNorm;
use crate::seed::Rng;

/// Networks and normaliser.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Agent {
    /// The action space.
    pub spec: ActionSpec,
    /// Flat parameter slots of each discrete choice.
    pub slots: Vec<Vec<usize>>,
    /// Discrete policy: obs → K logits.
    pub pol_d: Mlp,
    /// Parameter policy: obs → 2P (P mean pre-activations, P std pre-activations).
    pub pol_c: Mlp,
    /// Value: obs → 1 + K (V, then Q^d(s, k)).
    pub val: Mlp,
    /// Observation normaliser (identity statistics when disabled).
    pub norm: RunningNorm,
    /// Whether `norm` is applied.
    pub norm_obs: bool,
}

/// One sampled step of one env.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampled {
    /// Discrete choice.
    pub k: usize,
    /// Raw Gaussian sample (unit space, unclamped), every slot.
    pub x: Vec<f32>,
    /// log π^d(k|s).
    pub logp_d: f32,
    /// log π^c(x|k, s).
    pub logp_c: f32,
    /// V(s).
    pub value: f32,
    /// Q^d(s, k).
    pub qd: f32,
}

impl Agent {
    /// Fresh networks (orthogonal init: hidden √2, policy heads 0.01, value head 1).
    pub fn new(obs_dim: usize, spec: ActionSpec, cfg: &Config, rng: &mut Rng) -> Agent {
        let k = spec.choices.len();
        let p = spec.param_len();
        let slots = (0..k)
            .map(|c| (0..p).filter(|&i| spec.param_mask(c)[i]).collect())
            .collect();
        let sizes = |out: usize| {
            let mut s = vec![obs_dim];
            s.extend_from_slice(&cfg.hidden);
            s.push(out);
            s
        };
        let pol_d = Mlp::new(&sizes(k), 0.01, rng);
        let mut pol_c = Mlp::new(&sizes(2 * p), 0.01, rng);
        // std bias: softplus(b) + floor = init_std.
        let target = (cfg.init_std - MIN_STD).max(1e-3);
        let b = (target.exp() - 1.0).ln();
        if let Some(last) = pol_c.layers.last_mut() {
            for v in &mut last.b[p..] {
                *v = b;
            }
        }
        let val = Mlp::new(&sizes(1 + k), 1.0, rng);
        Agent {
            spec,
            slots,
            pol_d,
            pol_c,
            val,
            norm: RunningNorm::new(obs_dim),
            norm_obs: cfg.norm_obs,
        }
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.pol_d.inp()
    }

    /// Discrete choices K.
    pub fn n_choices(&self) -> usize {
        self.pol_d.out()
    }

    /// Parameter slots P.
    pub fn n_params(&self) -> usize {
        self.pol_c.out() / 2
    }

    /// Normalised copy of raw observations (identity when normalisation is off).
    pub fn normalize(&self, raw: &[f32], out: &mut Vec<f32>) {
        if self.norm_obs {
            self.norm.normalize(raw, out);
        } else {
            out.clear();
            out.extend_from_slice(raw);
        }
    }

    /// V(s) of `n` normalised observations.
    pub fn values(&self, obs: &[f32], n: usize) -> Vec<f32> {
        let mut c = Cache::default();
        self.val.forward(obs, n, &mut c);
        let w = self.val.out();
        c.output().chunks(w).map(|r| r[0]).collect()
    }

    /// Samples (or, `greedy`, takes the mode of) one action per row of `n` normalised observations.
    pub fn act(&self, obs: &[f32], n: usize, rng: &mut Rng, greedy: bool) -> Vec<Sampled> {
        let (mut cd, mut cc, mut cv) = (Cache::default(), Cache::default(), Cache::default());
        self.pol_d.forward(obs, n, &mut cd);
        self.pol_c.forward(obs, n, &mut cc);
        self.val.forward(obs, n, &mut cv);
        let (kk, pp, vw) = (self.pol_d.out(), self.pol_c.out(), self.val.out());
        (0..n)
            .map(|i| {
                let d = ParamDist {
                    logits: &cd.output()[i * kk..(i + 1) * kk],
                    head: &cc.output()[i * pp..(i + 1) * pp],
                    slots: &self.slots,
                };
                let (k, x) = if greedy { d.mode() } else { d.sample(rng) };
                let v = &cv.output()[i * vw..(i + 1) * vw];
                Sampled {
                    logp_d: d.logp_d(k),
                    logp_c: d.logp_c(k, &x),
                    value: v[0],
                    qd: v[1 + k],
                    k,
                    x,
                }
            })
            .collect()
    }

    /// The env action of choice `k` with unit parameters `x` (clamped to [−1, 1], mapped onto the
    /// spec's ranges).
    pub fn to_action(&self, k: usize, x: &[f32]) -> Action {
        let unit: Vec<f64> = x.iter().map(|&v| v as f64).collect();
        self.spec.decode_unit(k, &unit).unwrap_or(Action::NoOp)
    }
}

/// A trained agent as an [`agents::Policy`](crate::agents::Policy) (normaliser frozen), for
/// [`crate::agents::evaluate`].
pub struct LearnedPolicy {
    /// The agent.
    pub agent: Agent,
    /// Take the mode instead of sampling.
    pub greedy: bool,
    buf: Vec<f32>,
}

impl LearnedPolicy {
    /// Wraps `agent`, freezing its normaliser.
    pub fn new(mut agent: Agent, greedy: bool) -> LearnedPolicy {
        agent.norm.training = false;
        LearnedPolicy {
            agent,
            greedy,
            buf: Vec::new(),
        }
    }
}

impl Policy for LearnedPolicy {
    fn act(&mut self, input: &PolicyInput<'_>, rng: &mut Rng) -> Action {
        self.agent.normalize(input.obs, &mut self.buf);
        let s = self.agent.act(&self.buf, 1, rng, self.greedy);
        self.agent.to_action(s[0].k, &s[0].x)
    }
}
