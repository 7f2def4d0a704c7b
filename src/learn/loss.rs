//! The assembled loss of one minibatch and its gradient with respect to every parameter of the
//! three networks, for each algorithm; the unit the trainer splits across threads.
//!
//! # How it works
//! For a minibatch of `m` samples (normalised observations, stored actions and log-probs,
//! advantages already normalised over the whole minibatch, λ-returns), the loss is
//!
//! `L = (1/m) Σ_i [ ℓ_algo(r^d_i, r^c_i, Â_i, Â^c_i) + c1·ℓ_V(V(s_i), V_old, R_i)
//!       + c2·½(Q^d(s_i, a^d_i) − R_i)² (HA-PPO only) − c_ent·(H^d(s_i) + H^c(s_i, a^d_i)) ]
//!     + c3·Σ w²` (weights of all three networks, not biases),
//!
//! with `r^d = exp(log π^d − log π^d_old)`, `r^c` likewise, and `ℓ_algo` the per-sample policy
//! loss of [`ppo`], [`hppo`], [`pappo`] (either clip form) or [`happo`]. [`shard_grads`] evaluates the sample terms of a contiguous *shard* of the minibatch rows
//! (forward the three networks, per-sample derivatives with respect to the log-probs, entropy and
//! value outputs, then the networks' backward passes), with the factor `1/m` of the whole
//! minibatch, so the shards' gradients add up to the minibatch's. The trainer always cuts a
//! minibatch into [`GRAD_SHARDS`] shards whatever its thread count and adds the shards' gradients
//! in shard order, so a run is bit-identical for any `threads`. [`assembled_loss`] is the whole
//! loss of one minibatch, L2 included, in one shard: what `tests/cli/learn_grad.rs` checks against
//! finite differences.

use crate::learn::agent::Agent;
use crate::learn::dist::{Coefs, ParamDist};
use crate::learn::nn::{Cache, Grads};
use crate::learn::ppo::value_loss;
use crate::learn::{Algo, Config, PappoClip, happo, hppo, pappo, ppo};

/// Shards per minibatch (fixed, so that results do not depend on the thread count; the update
/// uses at most this many threads).
pub const GRAD_SHARDS: usize = 2;

/// One shard of a minibatch: row-major inputs and the stored rollout values of its samples.
#[derive(Clone, Copy, Debug)]
pub struct Batch<'a> {
    /// Normalised observations `[rows][obs_dim]`.
    pub obs: &'a [f32],
    /// Discrete actions.
    pub act_d: &'a [usize],
    /// Raw Gaussian samples `[rows][param_dim]`.
    pub act_c: &'a [f32],
    /// log π^d at collection.
    pub logp_d: &'a [f32],
    /// log π^c at collection.
    pub logp_c: &'a [f32],
    /// V at collection (value clipping).
    pub v_old: &'a [f32],
    /// Advantages (normalised over the minibatch when `norm_adv`).
    pub adv: &'a [f32],
    /// HA-PPO's parameter advantages (the same as `adv` for the other algorithms).
    pub adv_c: &'a [f32],
    /// λ-returns.
    pub ret: &'a [f32],
}

impl Batch<'_> {
    /// Rows.
    pub fn rows(&self) -> usize {
        self.act_d.len()
    }
}

/// The owned, row-major columns a [`Batch`] borrows: the trainer gathers each minibatch into one.
#[derive(Clone, Debug, Default)]
pub struct BatchColumns {
    /// `[rows][obs_dim]`.
    pub obs: Vec<f32>,
    /// `[rows]`.
    pub act_d: Vec<usize>,
    /// `[rows][param_dim]`.
    pub act_c: Vec<f32>,
    /// `[rows]`.
    pub logp_d: Vec<f32>,
    /// `[rows]`.
    pub logp_c: Vec<f32>,
    /// `[rows]`.
    pub v_old: Vec<f32>,
    /// `[rows]`.
    pub adv: Vec<f32>,
    /// `[rows]`.
    pub adv_c: Vec<f32>,
    /// `[rows]`.
    pub ret: Vec<f32>,
}

impl BatchColumns {
    /// The batch of every row.
    pub fn whole(&self) -> Batch<'_> {
        let rows = self.act_d.len();
        let obs_dim = self.obs.len().checked_div(rows).unwrap_or(0);
        let param_dim = self.act_c.len().checked_div(rows).unwrap_or(0);
        self.batch(0..rows, obs_dim, param_dim)
    }

    /// The batch of rows `rows` (`obs_dim` and `param_dim` wide in `obs` and `act_c`).
    pub fn batch(
        &self,
        rows: std::ops::Range<usize>,
        obs_dim: usize,
        param_dim: usize,
    ) -> Batch<'_> {
        let r = rows.start.min(rows.end)..rows.end;
        Batch {
            obs: &self.obs[r.start * obs_dim..r.end * obs_dim],
            act_d: &self.act_d[r.clone()],
            act_c: &self.act_c[r.start * param_dim..r.end * param_dim],
            logp_d: &self.logp_d[r.clone()],
            logp_c: &self.logp_c[r.clone()],
            v_old: &self.v_old[r.clone()],
            adv: &self.adv[r.clone()],
            adv_c: &self.adv_c[r.clone()],
            ret: &self.ret[r],
        }
    }
}

/// Sums over a shard's samples (divided by the sample count by the trainer).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShardStats {
    /// Σ of the per-sample assembled loss terms, divided by `m` (no L2).
    pub loss: f64,
    /// Σ policy loss.
    pub policy_loss: f64,
    /// Σ value loss.
    pub value_loss: f64,
    /// Σ Q^d loss.
    pub qd_loss: f64,
    /// Σ entropy.
    pub entropy: f64,
    /// Σ approximate joint KL.
    pub approx_kl: f64,
    /// Count of joint ratios outside the clip range.
    pub clip_frac: f64,
    /// Σ approximate KL of r^d.
    pub kl_d: f64,
    /// Σ approximate KL of r^c.
    pub kl_c: f64,
    /// Count of samples moving π^d.
    pub active_d: f64,
    /// Count of samples moving π^c.
    pub active_c: f64,
    /// Samples.
    pub samples: f64,
}

impl ShardStats {
    /// Adds `o` field by field.
    pub fn add(&mut self, o: &ShardStats) {
        self.loss += o.loss;
        self.policy_loss += o.policy_loss;
        self.value_loss += o.value_loss;
        self.qd_loss += o.qd_loss;
        self.entropy += o.entropy;
        self.approx_kl += o.approx_kl;
        self.clip_frac += o.clip_frac;
        self.kl_d += o.kl_d;
        self.kl_c += o.kl_c;
        self.active_d += o.active_d;
        self.active_c += o.active_c;
        self.samples += o.samples;
    }
}

/// Buffers of one shard, reused across minibatches.
#[derive(Clone, Debug)]
pub struct Workspace {
    cd: Cache,
    cc: Cache,
    cv: Cache,
    dlog: Vec<f32>,
    dhead: Vec<f32>,
    dval: Vec<f32>,
    /// Gradients of π^d, π^c, V (overwritten by [`shard_grads`]).
    pub g: [Grads; 3],
}

impl Workspace {
    /// Buffers shaped for `agent`'s networks.
    pub fn new(agent: &Agent) -> Workspace {
        Workspace {
            cd: Cache::default(),
            cc: Cache::default(),
            cv: Cache::default(),
            dlog: Vec::new(),
            dhead: Vec::new(),
            dval: Vec::new(),
            g: [
                agent.pol_d.zero_grads(),
                agent.pol_c.zero_grads(),
                agent.val.zero_grads(),
            ],
        }
    }
}

/// The per-sample policy loss of `cfg`'s algorithm: `(loss, dL/dlog π^d, dL/dlog π^c)`.
pub fn policy_terms(cfg: &Config, rd: f32, rc: f32, a: f32, ac: f32) -> (f32, f32, f32) {
    match cfg.algo {
        Algo::Ppo => ppo::policy_loss(rd, rc, a, cfg.clip),
        Algo::HPpo => hppo::policy_loss(rd, rc, a, cfg.clip),
        Algo::Pappo => match cfg.pappo_clip {
            PappoClip::Eq5 => pappo::policy_loss(rd, rc, a, cfg.clip),
            PappoClip::Factored => pappo::policy_loss_factored(rd, rc, a, cfg.clip),
        },
        Algo::HaPpo => happo::policy_loss(rd, rc, a, ac, cfg.clip),
        // The off-policy learners never reach the PPO loss (`Trainer::new` refuses them); PPO's
        // objective keeps this total.
        _ => ppo::policy_loss(rd, rc, a, cfg.clip),
    }
}

/// The sample terms of one shard (each weighted `inv` = 1/m of the whole minibatch): writes
/// their gradients into `ws.g` (overwriting) and returns the sums. An empty shard gives zero
/// gradients.
pub fn shard_grads(
    agent: &Agent,
    cfg: &Config,
    b: &Batch<'_>,
    inv: f32,
    ws: &mut Workspace,
) -> ShardStats {
    for g in &mut ws.g {
        g.zero();
    }
    let m = b.rows();
    let mut acc = ShardStats::default();
    if m == 0 {
        return acc;
    }
    let (k_n, p2, vw) = (agent.n_choices(), agent.pol_c.out(), agent.val.out());
    let p = p2 / 2;
    agent.pol_d.forward(b.obs, m, &mut ws.cd);
    agent.pol_c.forward(b.obs, m, &mut ws.cc);
    agent.val.forward(b.obs, m, &mut ws.cv);
    ws.dlog.clear();
    ws.dlog.resize(m * k_n, 0.0);
    ws.dhead.clear();
    ws.dhead.resize(m * p2, 0.0);
    ws.dval.clear();
    ws.dval.resize(m * vw, 0.0);
    for r in 0..m {
        let dist = ParamDist {
            logits: &ws.cd.output()[r * k_n..(r + 1) * k_n],
            head: &ws.cc.output()[r * p2..(r + 1) * p2],
            slots: &agent.slots,
        };
        let k = b.act_d[r];
        let xs = &b.act_c[r * p..(r + 1) * p];
        let (lpd, lpc) = (dist.logp_d(k), dist.logp_c(k, xs));
        let (dd, dc) = (lpd - b.logp_d[r], lpc - b.logp_c[r]);
        let (rd, rc) = (dd.exp(), dc.exp());
        let (pl, g_d, g_c) = policy_terms(cfg, rd, rc, b.adv[r], b.adv_c[r]);
        let coefs = Coefs {
            logp_d: g_d * inv,
            logp_c: g_c * inv,
            ent_d: -cfg.ent_coef * inv,
            ent_c: -cfg.ent_coef * inv,
        };
        dist.grad_logits(k, &coefs, &mut ws.dlog[r * k_n..(r + 1) * k_n]);
        dist.grad_head(k, xs, &coefs, &mut ws.dhead[r * p2..(r + 1) * p2]);
        let vout = &ws.cv.output()[r * vw..(r + 1) * vw];
        let (vl, dv) = value_loss(cfg.value_loss, vout[0], b.v_old[r], b.ret[r], cfg.clip);
        ws.dval[r * vw] = cfg.vf_coef * dv * inv;
        let mut sample = pl as f64 + (cfg.vf_coef * vl) as f64;
        if cfg.algo == Algo::HaPpo {
            let dq = vout[1 + k] - b.ret[r];
            ws.dval[r * vw + 1 + k] = cfg.qd_coef * dq * inv;
            let ql = 0.5 * (dq * dq) as f64;
            acc.qd_loss += ql;
            sample += cfg.qd_coef as f64 * ql;
        }
        let ent = (dist.entropy_d() + dist.entropy_c(k)) as f64;
        sample -= cfg.ent_coef as f64 * ent;
        acc.loss += sample * inv as f64;
        let lr_joint = dd + dc;
        let rj = lr_joint.exp();
        acc.policy_loss += pl as f64;
        acc.value_loss += vl as f64;
        acc.entropy += ent;
        acc.approx_kl += ((rj - 1.0) - lr_joint) as f64;
        acc.clip_frac += f64::from(u8::from((rj - 1.0).abs() > cfg.clip));
        acc.kl_d += ((rd - 1.0) - dd) as f64;
        acc.kl_c += ((rc - 1.0) - dc) as f64;
        acc.active_d += f64::from(u8::from(g_d != 0.0));
        acc.active_c += f64::from(u8::from(g_c != 0.0));
        acc.samples += 1.0;
    }
    let [gd, gc, gv] = &mut ws.g;
    agent.pol_d.backward(&ws.cd, &ws.dlog, gd);
    agent.pol_c.backward(&ws.cc, &ws.dhead, gc);
    agent.val.backward(&ws.cv, &ws.dval, gv);
    acc
}

/// The whole loss of one minibatch `b` (L2 included) and its gradients `[π^d, π^c, V]`, computed
/// in one shard (the advantages are used as given: normalise them first, as the trainer does).
pub fn assembled_loss(agent: &Agent, cfg: &Config, b: &Batch<'_>) -> (f64, [Grads; 3]) {
    let mut ws = Workspace::new(agent);
    let inv = 1.0 / b.rows().max(1) as f32;
    let s = shard_grads(agent, cfg, b, inv, &mut ws);
    let [mut gd, mut gc, mut gv] = ws.g;
    agent.pol_d.add_l2(cfg.l2, &mut gd);
    agent.pol_c.add_l2(cfg.l2, &mut gc);
    agent.val.add_l2(cfg.l2, &mut gv);
    let l2 = cfg.l2 as f64 * (agent.pol_d.l2() + agent.pol_c.l2() + agent.val.l2());
    (s.loss + l2, [gd, gc, gv])
}

/// Adds `src` into `dst` entry by entry (the same shapes).
pub fn add_grads(dst: &mut Grads, src: &Grads) {
    for ((dw, db), (sw, sb)) in dst.layers.iter_mut().zip(&src.layers) {
        for (d, s) in dw.iter_mut().zip(sw) {
            *d += s;
        }
        for (d, s) in db.iter_mut().zip(sb) {
            *d += s;
        }
    }
}

/// Copies `src` into `dst` (the same shapes), without allocating.
pub fn copy_grads(dst: &mut Grads, src: &Grads) {
    for ((dw, db), (sw, sb)) in dst.layers.iter_mut().zip(&src.layers) {
        dw.copy_from_slice(sw);
        db.copy_from_slice(sb);
    }
}
