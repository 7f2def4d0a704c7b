//! The trainer: collect a `[T][B]` rollout from a [`VecEnv`], compute GAE, run `epochs` passes of
//! shuffled minibatches through the algorithm's objective, log metrics, save checkpoints.
//!
//! # One update, step by step
//! 1. Rollout: for T steps, fold the raw observations into the running normaliser, normalise,
//!    sample (k, x) per env, step the VecEnv; truncated envs get `V(normalise(final_obs))` as
//!    their bootstrap value.
//! 2. GAE ([`compute_gae`]); HA-PPO also forms `Â^c = Â + V − Q^d` ([`happo::param_advantages`]).
//! 3. For each minibatch: advantages normalised within the minibatch; forward the three networks;
//!    per sample, the algorithm's policy loss gives dL/dlog π^d and dL/dlog π^c, the entropy bonus
//!    and value/Q^d losses their own derivatives; backward; L2 term; one global grad-norm clip over
//!    all three networks; one Adam step each with the (annealed) learning rate.
//!
//! Everything runs on the calling thread with one RNG stream, so a run is bit-reproducible for a
//! fixed seed (and env thread count, which does not change env results either).

use std::collections::VecDeque;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::agents::{EvalReport, evaluate};
use crate::hfo::spec::ActionSpec;
use crate::hfo::{EnvError, TaskConfig, VecEnv};
use crate::learn::agent::{Agent, LearnedPolicy};
use crate::learn::buffer::RolloutBuffer;
use crate::learn::checkpoint::{Checkpoint, CheckpointError, TrainState, VERSION};
use crate::learn::dist::{Coefs, ParamDist};
use crate::learn::gae::{GaeInput, compute_gae};
use crate::learn::nn::{Adam, Cache, Grads, clip_global_norm};
use crate::learn::ppo::value_loss;
use crate::learn::{Algo, Config, PappoClip, happo, hppo, pappo, ppo};
use crate::seed::{Seed, Stream};

/// Learner errors.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// Environment failure.
    #[error("environment: {0}")]
    Env(#[from] EnvError),
    /// Checkpoint failure.
    #[error("{0}")]
    Checkpoint(#[from] CheckpointError),
    /// Output files.
    #[error("{path}: {err}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        err: std::io::Error,
    },
    /// Invalid configuration or task/algorithm mismatch.
    #[error("invalid configuration: {0}")]
    Config(String),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, LearnError>;

/// One row of `metrics.csv` / `metrics.jsonl` (one per update). Missing fields read as 0, so rows
/// written before a column existed still load.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Metrics {
    /// Updates done.
    pub update: u64,
    /// Env steps done.
    pub steps: u64,
    /// Episodes finished so far.
    pub episodes: u64,
    /// Mean return of the last (up to) 100 episodes.
    pub ep_return: f64,
    /// Success rate of the last (up to) 100 episodes.
    pub success_rate: f64,
    /// Mean length of the last (up to) 100 episodes.
    pub ep_len: f64,
    /// Mean policy loss.
    pub policy_loss: f64,
    /// Mean value loss.
    pub value_loss: f64,
    /// Mean Q^d loss (HA-PPO).
    pub qd_loss: f64,
    /// Mean entropy (discrete + chosen parameters).
    pub entropy: f64,
    /// Mean approximate KL of the joint ratio ((r − 1) − ln r).
    pub approx_kl: f64,
    /// Fraction of samples with |r − 1| > ε.
    pub clip_frac: f64,
    /// Mean global gradient norm before clipping.
    pub grad_norm: f64,
    /// Learning rate of this update.
    pub lr: f64,
    /// Env steps per second, end to end, over the run so far.
    pub steps_per_sec: f64,
    /// Wall seconds since the start.
    pub secs: f64,
    /// Seconds of this update's rollout (env steps + acting).
    pub rollout_secs: f64,
    /// Seconds of this update's optimisation (GAE + epochs).
    pub learn_secs: f64,
    /// Mean approximate KL of the discrete policy's ratio r^d.
    pub kl_d: f64,
    /// Mean approximate KL of the parameter policy's ratio r^c.
    pub kl_c: f64,
    /// Fraction of samples whose policy loss has a non-zero gradient for π^d.
    pub active_d: f64,
    /// Fraction of samples whose policy loss has a non-zero gradient for π^c.
    pub active_c: f64,
    /// Mean cosine between consecutive minibatch gradients of π^d's network (before clipping
    /// and L2): near 0 or below means the steps cancel under Adam's momentum.
    pub cos_d: f64,
    /// The same for π^c's network.
    pub cos_c: f64,
}

/// Cosine similarity of two gradients of one network.
fn cosine(a: &Grads, b: &Grads) -> f64 {
    let (mut ab, mut aa, mut bb) = (0f64, 0f64, 0f64);
    for ((wa, ba), (wb, bb_)) in a.layers.iter().zip(&b.layers) {
        for (x, y) in wa.iter().chain(ba).zip(wb.iter().chain(bb_)) {
            let (x, y) = (*x as f64, *y as f64);
            ab += x * y;
            aa += x * x;
            bb += y * y;
        }
    }
    if aa > 0.0 && bb > 0.0 {
        ab / (aa * bb).sqrt()
    } else {
        0.0
    }
}

impl Metrics {
    /// CSV header.
    pub const CSV_HEADER: &'static str = "update,steps,episodes,ep_return,success_rate,ep_len,policy_loss,value_loss,qd_loss,entropy,approx_kl,clip_frac,grad_norm,lr,steps_per_sec,secs,rollout_secs,learn_secs,kl_d,kl_c,active_d,active_c,cos_d,cos_c";

    /// One CSV row.
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.update,
            self.steps,
            self.episodes,
            self.ep_return,
            self.success_rate,
            self.ep_len,
            self.policy_loss,
            self.value_loss,
            self.qd_loss,
            self.entropy,
            self.approx_kl,
            self.clip_frac,
            self.grad_norm,
            self.lr,
            self.steps_per_sec,
            self.secs,
            self.rollout_secs,
            self.learn_secs,
            self.kl_d,
            self.kl_c,
            self.active_d,
            self.active_c,
            self.cos_d,
            self.cos_c
        )
    }
}

/// The training loop state.
pub struct Trainer {
    /// Configuration.
    pub cfg: Config,
    /// Task.
    pub task: TaskConfig,
    /// Networks and normaliser.
    pub agent: Agent,
    /// Optimisers, position, RNG.
    pub state: TrainState,
    venv: VecEnv,
    obs: Vec<f32>,
    buf: RolloutBuffer,
    ep_ret: Vec<f64>,
    ep_len: Vec<u64>,
    window: VecDeque<(f64, bool, u64)>,
    episodes: u64,
    t0: Instant,
    steps_at_start: u64,
}

impl Trainer {
    /// A fresh trainer.
    pub fn new(cfg: Config, task: TaskConfig) -> Result<Trainer> {
        cfg.validate().map_err(LearnError::Config)?;
        // The same Agent2D-like scripted players as the evaluation (`Env::new`), so a policy is
        // evaluated against the goalie it trained with.
        let venv = VecEnv::new(&task, cfg.num_envs, cfg.env_threads)?;
        if venv.env(0).agent_ids().len() != 1 {
            return Err(LearnError::Config(format!(
                "task `{}` has {} learning agents; the learners control exactly one",
                task.name,
                venv.env(0).agent_ids().len()
            )));
        }
        let spec = ActionSpec::hfo_low_level();
        let mut init = Seed(cfg.seed).stream(Stream::Learner, 0);
        let agent = Agent::new(venv.obs_per_env(), spec, &cfg, &mut init);
        let adam = [
            Adam::new(&agent.pol_d),
            Adam::new(&agent.pol_c),
            Adam::new(&agent.val),
        ];
        let state = TrainState {
            adam,
            steps: 0,
            updates: 0,
            rng: Seed(cfg.seed).stream(Stream::Learner, 1),
        };
        Trainer::assemble(cfg, task, agent, state, venv)
    }

    /// Resumes from a checkpoint that has its training state (envs restart from fresh episodes).
    pub fn resume(ck: Checkpoint) -> Result<Trainer> {
        let state = ck.train.ok_or_else(|| {
            LearnError::Config("checkpoint has no training state to resume".into())
        })?;
        let venv = VecEnv::new(&ck.task, ck.config.num_envs, ck.config.env_threads)?;
        if venv.obs_per_env() != ck.agent.obs_dim() {
            return Err(LearnError::Config(format!(
                "checkpoint observation width {} does not match task `{}` ({})",
                ck.agent.obs_dim(),
                ck.task.name,
                venv.obs_per_env()
            )));
        }
        Trainer::assemble(ck.config, ck.task, ck.agent, state, venv)
    }

    fn assemble(
        cfg: Config,
        task: TaskConfig,
        mut agent: Agent,
        state: TrainState,
        mut venv: VecEnv,
    ) -> Result<Trainer> {
        agent.norm.training = true;
        let b = cfg.num_envs;
        let obs = venv
            .reset(Some(
                cfg.seed.wrapping_add(state.updates.wrapping_mul(7919)),
            ))?
            .to_vec();
        let buf = RolloutBuffer::new(cfg.horizon, b, agent.obs_dim(), agent.n_params());
        Ok(Trainer {
            steps_at_start: state.steps,
            cfg,
            task,
            agent,
            state,
            venv,
            obs,
            buf,
            ep_ret: vec![0.0; b],
            ep_len: vec![0; b],
            window: VecDeque::new(),
            episodes: 0,
            t0: Instant::now(),
        })
    }

    /// Updates in the whole run.
    pub fn total_updates(&self) -> u64 {
        let per = (self.cfg.horizon * self.cfg.num_envs) as u64;
        self.cfg.total_steps.div_ceil(per).max(1)
    }

    /// True when the step budget is spent.
    pub fn done(&self) -> bool {
        self.state.updates >= self.total_updates()
    }

    /// The checkpoint of the current state.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            version: VERSION,
            config: self.cfg.clone(),
            task: self.task.clone(),
            agent: self.agent.clone(),
            train: Some(self.state.clone()),
        }
    }

    /// Collects one rollout into the buffer.
    fn rollout(&mut self) -> Result<()> {
        let (tt, b, d, p) = (
            self.cfg.horizon,
            self.cfg.num_envs,
            self.agent.obs_dim(),
            self.agent.n_params(),
        );
        let mut nobs = Vec::new();
        let mut fobs = Vec::new();
        for t in 0..tt {
            if self.agent.norm_obs {
                self.agent.norm.update(&self.obs);
            }
            self.agent.normalize(&self.obs, &mut nobs);
            let s = self.agent.act(&nobs, b, &mut self.state.rng, false);
            let base = t * b;
            self.buf.obs[base * d..(base + b) * d].copy_from_slice(&nobs);
            let actions: Vec<_> = s.iter().map(|x| self.agent.to_action(x.k, &x.x)).collect();
            for (e, x) in s.into_iter().enumerate() {
                let i = base + e;
                self.buf.act_d[i] = x.k;
                self.buf.act_c[i * p..(i + 1) * p].copy_from_slice(&x.x);
                self.buf.logp_d[i] = x.logp_d;
                self.buf.logp_c[i] = x.logp_c;
                self.buf.values[i] = x.value;
                self.buf.qd[i] = x.qd;
            }
            self.venv.step(&actions)?;
            let mut trunc_envs = Vec::new();
            fobs.clear();
            for e in 0..b {
                let i = base + e;
                let r = self.venv.rewards()[e];
                let (term, trunc) = (self.venv.terminated()[e], self.venv.truncated()[e]);
                self.buf.rewards[i] = r * self.cfg.reward_scale;
                self.buf.terminated[i] = term;
                self.buf.truncated[i] = trunc && !term;
                self.buf.final_values[i] = 0.0;
                self.ep_ret[e] += r as f64;
                self.ep_len[e] += 1;
                if trunc && !term {
                    if let Some(f) = &self.venv.infos()[e].final_obs {
                        trunc_envs.push(e);
                        fobs.extend_from_slice(f);
                    } else {
                        // No final observation: treat as terminal rather than bootstrap from the
                        // next episode's first state.
                        self.buf.truncated[i] = false;
                        self.buf.terminated[i] = true;
                    }
                }
                if term || trunc {
                    let success = self.venv.infos()[e].success;
                    self.window
                        .push_back((self.ep_ret[e], success, self.ep_len[e]));
                    if self.window.len() > 100 {
                        self.window.pop_front();
                    }
                    self.episodes += 1;
                    self.ep_ret[e] = 0.0;
                    self.ep_len[e] = 0;
                }
            }
            if !trunc_envs.is_empty() {
                self.agent.normalize(&fobs, &mut nobs);
                let v = self.agent.values(&nobs, trunc_envs.len());
                for (j, e) in trunc_envs.into_iter().enumerate() {
                    self.buf.final_values[base + e] = v[j];
                }
            }
            self.obs.copy_from_slice(self.venv.obs());
        }
        Ok(())
    }

    /// One rollout and one update; returns the update's metrics.
    pub fn iterate(&mut self) -> Result<Metrics> {
        let t_roll = Instant::now();
        self.rollout()?;
        let rollout_secs = t_roll.elapsed().as_secs_f64();
        let t_learn = Instant::now();
        let mut nobs = Vec::new();
        self.agent.normalize(&self.obs, &mut nobs);
        let last_values = self.agent.values(&nobs, self.cfg.num_envs);
        let (adv, ret) = compute_gae(
            &GaeInput {
                t: self.buf.t,
                b: self.buf.b,
                rewards: &self.buf.rewards,
                values: &self.buf.values,
                terminated: &self.buf.terminated,
                truncated: &self.buf.truncated,
                final_values: &self.buf.final_values,
                last_values: &last_values,
            },
            self.cfg.gamma,
            self.cfg.gae_lambda,
        );
        let adv_c = if self.cfg.algo == Algo::HaPpo {
            happo::param_advantages(&adv, &self.buf.values, &self.buf.qd)
        } else {
            adv.clone()
        };
        let frac = 1.0 - self.state.updates as f32 / self.total_updates() as f32;
        let lr = if self.cfg.anneal_lr {
            self.cfg.lr * frac
        } else {
            self.cfg.lr
        };
        let mut m = self.update(&adv, &adv_c, &ret, lr);
        m.rollout_secs = rollout_secs;
        m.learn_secs = t_learn.elapsed().as_secs_f64();
        self.state.updates += 1;
        self.state.steps += self.buf.len() as u64;
        let n = self.window.len().max(1) as f64;
        m.update = self.state.updates;
        m.steps = self.state.steps;
        m.episodes = self.episodes;
        m.ep_return = self.window.iter().map(|w| w.0).sum::<f64>() / n;
        m.success_rate = self.window.iter().filter(|w| w.1).count() as f64 / n;
        m.ep_len = self.window.iter().map(|w| w.2 as f64).sum::<f64>() / n;
        m.lr = lr as f64;
        m.secs = self.t0.elapsed().as_secs_f64();
        m.steps_per_sec = (self.state.steps - self.steps_at_start) as f64 / m.secs.max(1e-9);
        Ok(m)
    }

    /// Episodes in the metrics window (up to 100).
    pub fn window_len(&self) -> usize {
        self.window.len()
    }

    /// The PPO epochs over the buffer.
    fn update(&mut self, adv: &[f32], adv_c: &[f32], ret: &[f32], lr: f32) -> Metrics {
        let cfg = self.cfg.clone();
        let n = self.buf.len();
        let (d, p2, k_n) = (
            self.agent.obs_dim(),
            self.agent.pol_c.out(),
            self.agent.n_choices(),
        );
        let vw = self.agent.val.out();
        let p = p2 / 2;
        let mut idx: Vec<usize> = (0..n).collect();
        let (mut cd, mut cc, mut cv) = (Cache::default(), Cache::default(), Cache::default());
        let mut gd = self.agent.pol_d.zero_grads();
        let mut gc = self.agent.pol_c.zero_grads();
        let mut gv = self.agent.val.zero_grads();
        let mut acc = Metrics::default();
        let mut samples = 0f64;
        let mut mbs = 0f64;
        let mut prev: Option<(Grads, Grads)> = None;
        let mut pairs = 0f64;
        let mut x = Vec::new();
        for _ in 0..cfg.epochs {
            self.state.rng.shuffle(&mut idx);
            for mb in idx.chunks(cfg.minibatch) {
                let m = mb.len();
                x.clear();
                for &i in mb {
                    x.extend_from_slice(&self.buf.obs[i * d..(i + 1) * d]);
                }
                self.agent.pol_d.forward(&x, m, &mut cd);
                self.agent.pol_c.forward(&x, m, &mut cc);
                self.agent.val.forward(&x, m, &mut cv);
                let stats = |v: &mut Vec<f32>| {
                    if cfg.norm_adv && v.len() > 1 {
                        let mean = v.iter().sum::<f32>() / v.len() as f32;
                        let var = v.iter().map(|a| (a - mean) * (a - mean)).sum::<f32>()
                            / (v.len() - 1) as f32;
                        let sd = var.sqrt() + 1e-8;
                        v.iter_mut().for_each(|a| *a = (*a - mean) / sd);
                    }
                };
                let mut a: Vec<f32> = mb.iter().map(|&i| adv[i]).collect();
                stats(&mut a);
                let mut ac: Vec<f32> = mb.iter().map(|&i| adv_c[i]).collect();
                stats(&mut ac);
                let mut dlog = vec![0.0f32; m * k_n];
                let mut dhead = vec![0.0f32; m * p2];
                let mut dval = vec![0.0f32; m * vw];
                let inv = 1.0 / m as f32;
                for (r, &i) in mb.iter().enumerate() {
                    let dist = ParamDist {
                        logits: &cd.output()[r * k_n..(r + 1) * k_n],
                        head: &cc.output()[r * p2..(r + 1) * p2],
                        slots: &self.agent.slots,
                    };
                    let k = self.buf.act_d[i];
                    let xs = &self.buf.act_c[i * p..(i + 1) * p];
                    let (lpd, lpc) = (dist.logp_d(k), dist.logp_c(k, xs));
                    let (dd, dc) = (lpd - self.buf.logp_d[i], lpc - self.buf.logp_c[i]);
                    let (rd, rc) = (dd.exp(), dc.exp());
                    let (pl, g_d, g_c) = match cfg.algo {
                        Algo::Ppo => ppo::policy_loss(rd, rc, a[r], cfg.clip),
                        Algo::HPpo => hppo::policy_loss(rd, rc, a[r], cfg.clip),
                        Algo::Pappo => match cfg.pappo_clip {
                            PappoClip::Eq5 => pappo::policy_loss(rd, rc, a[r], cfg.clip),
                            PappoClip::Factored => {
                                pappo::policy_loss_factored(rd, rc, a[r], cfg.clip)
                            }
                        },
                        Algo::HaPpo => happo::policy_loss(rd, rc, a[r], ac[r], cfg.clip),
                    };
                    let coefs = Coefs {
                        logp_d: g_d * inv,
                        logp_c: g_c * inv,
                        ent_d: -cfg.ent_coef * inv,
                        ent_c: -cfg.ent_coef * inv,
                    };
                    dist.grad_logits(k, &coefs, &mut dlog[r * k_n..(r + 1) * k_n]);
                    dist.grad_head(k, xs, &coefs, &mut dhead[r * p2..(r + 1) * p2]);
                    let vout = &cv.output()[r * vw..(r + 1) * vw];
                    let (vl, dv) = value_loss(
                        cfg.value_loss,
                        vout[0],
                        self.buf.values[i],
                        ret[i],
                        cfg.clip,
                    );
                    dval[r * vw] = cfg.vf_coef * dv * inv;
                    if cfg.algo == Algo::HaPpo {
                        let dq = vout[1 + k] - ret[i];
                        dval[r * vw + 1 + k] = cfg.qd_coef * dq * inv;
                        acc.qd_loss += 0.5 * (dq * dq) as f64;
                    }
                    let lr_joint = dd + dc;
                    let rj = lr_joint.exp();
                    acc.policy_loss += pl as f64;
                    acc.value_loss += vl as f64;
                    acc.entropy += (dist.entropy_d() + dist.entropy_c(k)) as f64;
                    acc.approx_kl += ((rj - 1.0) - lr_joint) as f64;
                    acc.clip_frac += f64::from(u8::from((rj - 1.0).abs() > cfg.clip));
                    acc.kl_d += ((rd - 1.0) - dd) as f64;
                    acc.kl_c += ((rc - 1.0) - dc) as f64;
                    acc.active_d += f64::from(u8::from(g_d != 0.0));
                    acc.active_c += f64::from(u8::from(g_c != 0.0));
                    samples += 1.0;
                }
                gd.zero();
                gc.zero();
                gv.zero();
                self.agent.pol_d.backward(&cd, &dlog, &mut gd);
                self.agent.pol_c.backward(&cc, &dhead, &mut gc);
                if let Some((pd, pc)) = &prev {
                    acc.cos_d += cosine(pd, &gd);
                    acc.cos_c += cosine(pc, &gc);
                    pairs += 1.0;
                }
                prev = Some((gd.clone(), gc.clone()));
                self.agent.val.backward(&cv, &dval, &mut gv);
                self.agent.pol_d.add_l2(cfg.l2, &mut gd);
                self.agent.pol_c.add_l2(cfg.l2, &mut gc);
                self.agent.val.add_l2(cfg.l2, &mut gv);
                acc.grad_norm +=
                    clip_global_norm(&mut [&mut gd, &mut gc, &mut gv], cfg.max_grad_norm as f64);
                mbs += 1.0;
                let [ad, ac_, av] = &mut self.state.adam;
                ad.step(&mut self.agent.pol_d, &gd, lr);
                ac_.step(&mut self.agent.pol_c, &gc, lr);
                av.step(&mut self.agent.val, &gv, lr);
            }
        }
        let s = samples.max(1.0);
        acc.policy_loss /= s;
        acc.value_loss /= s;
        acc.qd_loss /= s;
        acc.entropy /= s;
        acc.approx_kl /= s;
        acc.clip_frac /= s;
        acc.kl_d /= s;
        acc.kl_c /= s;
        acc.active_d /= s;
        acc.active_c /= s;
        acc.cos_d /= pairs.max(1.0);
        acc.cos_c /= pairs.max(1.0);
        acc.grad_norm /= mbs.max(1.0);
        acc
    }
}

/// Where `train` put its files.
#[derive(Clone, Debug)]
pub struct TrainSummary {
    /// Output directory.
    pub out: PathBuf,
    /// Metrics of the last update.
    pub last: Metrics,
    /// The final checkpoint (also written to `latest.json`).
    pub checkpoint: Checkpoint,
    /// The run was stopped by `progress` before its budget (resume from `latest.json`).
    pub stopped: bool,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> LearnError + '_ {
    move |err| LearnError::Io {
        path: path.display().to_string(),
        err,
    }
}

/// Reads `metrics.jsonl` (one [`Metrics`] per line), naming the file and line of a bad one.
pub fn read_metrics(path: &Path) -> Result<Vec<Metrics>> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
        .map(|(i, l)| {
            serde_json::from_str(l)
                .map_err(|e| LearnError::Config(format!("{}:{}: {e}", path.display(), i + 1)))
        })
        .collect()
}

/// Evaluates a checkpointed agent on its task with the frozen normaliser.
pub fn evaluate_agent(
    ck: &Checkpoint,
    episodes: u64,
    seed: u64,
    greedy: bool,
    progress: impl FnMut(u64),
) -> Result<EvalReport> {
    evaluate_agent_on(ck, &ck.task, episodes, seed, greedy, progress)
}

/// Evaluates a checkpointed agent on `task` (e.g. trained on `against-keeper-easy`, evaluated on
/// `against-keeper`); the observation widths must match.
pub fn evaluate_agent_on(
    ck: &Checkpoint,
    task: &TaskConfig,
    episodes: u64,
    seed: u64,
    greedy: bool,
    progress: impl FnMut(u64),
) -> Result<EvalReport> {
    let mut env = crate::hfo::Env::new(task.clone())?;
    if env.obs_dim() != ck.agent.obs_dim() || env.agent_ids().len() != 1 {
        return Err(LearnError::Config(format!(
            "checkpoint observation width {} (one agent) does not match task `{}` ({} agent(s) of width {})",
            ck.agent.obs_dim(),
            task.name,
            env.agent_ids().len(),
            env.obs_dim()
        )));
    }
    let mut pol = LearnedPolicy::new(ck.agent.clone(), greedy);
    let name = format!(
        "{}{}",
        ck.config.algo.name(),
        if greedy { " (greedy)" } else { "" }
    );
    Ok(evaluate(
        &mut env, &mut pol, &name, episodes, seed, progress,
    )?)
}

/// Trains `trainer` to its budget, writing into `out`: `config.toml`, `task.toml`, `metrics.csv`,
/// `metrics.jsonl`, `latest.json` (every `checkpoint_every` updates and at the end), `best.json`
/// (best 100-episode success rate). `progress` sees every update's metrics; it returns false to
/// stop early (the latest checkpoint is written first). The run report (evaluation, learning
/// curve, heatmap, video) is the `halffield` binary's, written from the final checkpoint.
pub fn train(
    mut trainer: Trainer,
    out: &Path,
    mut progress: impl FnMut(&Metrics) -> bool,
) -> Result<TrainSummary> {
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let cfg_text = toml::to_string(&trainer.cfg).map_err(|e| LearnError::Config(e.to_string()))?;
    let p = out.join("config.toml");
    std::fs::write(&p, cfg_text).map_err(io_err(&p))?;
    let p = out.join("task.toml");
    std::fs::write(&p, trainer.task.to_toml()).map_err(io_err(&p))?;
    let csv_path = out.join("metrics.csv");
    let jsonl_path = out.join("metrics.jsonl");
    let resumed = trainer.state.updates > 0;
    let open = |p: &Path| {
        std::fs::OpenOptions::new()
            .create(true)
            .append(resumed)
            .write(true)
            .truncate(!resumed)
            .open(p)
            .map_err(io_err(p))
    };
    let mut csv = open(&csv_path)?;
    let mut jsonl = open(&jsonl_path)?;
    if !resumed {
        writeln!(csv, "{}", Metrics::CSV_HEADER).map_err(io_err(&csv_path))?;
    }
    let latest = out.join("latest.json");
    let best = out.join("best.json");
    let mut best_rate = -1.0;
    let mut last = Metrics::default();
    let mut stopped = false;
    while !trainer.done() {
        last = trainer.iterate()?;
        writeln!(csv, "{}", last.csv()).map_err(io_err(&csv_path))?;
        let line = serde_json::to_string(&last).map_err(|e| LearnError::Config(e.to_string()))?;
        writeln!(jsonl, "{line}").map_err(io_err(&jsonl_path))?;
        if trainer.window_len() >= 50 && last.success_rate > best_rate {
            best_rate = last.success_rate;
            trainer.checkpoint().save(&best)?;
        }
        let keep_going = progress(&last);
        if trainer
            .state
            .updates
            .is_multiple_of(trainer.cfg.checkpoint_every.max(1))
            || !keep_going
        {
            trainer.checkpoint().save(&latest)?;
        }
        if !keep_going {
            stopped = true;
            break;
        }
    }
    let ck = trainer.checkpoint();
    ck.save(&latest)?;
    Ok(TrainSummary {
        out: out.to_path_buf(),
        last,
        checkpoint: ck,
        stopped,
    })
}
