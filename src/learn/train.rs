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

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use crate::agents::EvalReport;
use crate::hfo::spec::ActionSpec;
use crate::hfo::{TaskConfig, VecEnv};
use crate::learn::agent::Agent;
use crate::learn::buffer::RolloutBuffer;
use crate::learn::checkpoint::{Checkpoint, Tally, TrainState, VERSION};
use crate::learn::gae::{GaeInput, compute_gae};
use crate::learn::loss::{
    BatchColumns, GRAD_SHARDS, ShardStats, Workspace, add_grads, copy_grads, shard_grads,
};
use crate::learn::nn::{Adam, Grads, clip_global_norm};
use crate::learn::offpolicy::Saved;
use crate::learn::run::{
    EnvEpisodes, EpisodeWindow, MetricsFiles, RunCheckpoints, RunClock, RunSummary, io_err,
    one_learning_agent, run_rows, training_envs,
};
pub use crate::learn::run::{LearnError, Metrics, Result, RowTrainer};
use crate::learn::{Algo, Config, happo};
use crate::seed::{Seed, Stream};

/// Cosine similarity of two gradients of one network.
fn cosine(a: &Grads, b: &Grads) -> f64 {
    // f32 sums over chunks of 8 (vectorised), accumulated in f64, tensor by tensor.
    let dots = |x: &[f32], y: &[f32]| -> (f64, f64, f64) {
        let (mut ab, mut aa, mut bb) = (0f64, 0f64, 0f64);
        for (cx, cy) in x.chunks(8).zip(y.chunks(8)) {
            let (mut s_ab, mut s_aa, mut s_bb) = (0f32, 0f32, 0f32);
            for (p, q) in cx.iter().zip(cy) {
                s_ab += p * q;
                s_aa += p * p;
                s_bb += q * q;
            }
            ab += s_ab as f64;
            aa += s_aa as f64;
            bb += s_bb as f64;
        }
        (ab, aa, bb)
    };
    let (mut ab, mut aa, mut bb) = (0f64, 0f64, 0f64);
    for ((wa, ba), (wb, bb_)) in a.layers.iter().zip(&b.layers) {
        for (x, y) in [(wa, wb), (ba, bb_)] {
            let (p, q, r) = dots(x, y);
            ab += p;
            aa += q;
            bb += r;
        }
    }
    if aa > 0.0 && bb > 0.0 {
        ab / (aa * bb).sqrt()
    } else {
        0.0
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
    /// Optimisers, position, RNG (its `envs` and `tally` are `None`: the live ones are the
    /// trainer's, and [`Trainer::checkpoint`] fills them in).
    pub state: TrainState,
    venv: VecEnv,
    obs: Vec<f32>,
    buf: RolloutBuffer,
    eps: EnvEpisodes,
    episodes: u64,
    clock: RunClock,
    best_rate: f64,
}

impl Trainer {
    /// A fresh trainer.
    pub fn new(cfg: Config, task: TaskConfig) -> Result<Trainer> {
        cfg.validate().map_err(LearnError::Config)?;
        if cfg.algo.is_off_policy() {
            return Err(LearnError::Config(format!(
                "`{}` is an off-policy learner: train it with `learn::offpolicy`, not the PPO trainer",
                cfg.algo.name()
            )));
        }
        // The same Agent2D-like scripted players as the evaluation (`Env::new`), so a policy is
        // evaluated against the goalie it trained with.
        let venv = VecEnv::new(&task, cfg.num_envs, cfg.env_threads.max(cfg.threads))?;
        one_learning_agent(&task.name, venv.env(0).agent_ids().len())?;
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
            envs: None,
            tally: None,
        };
        Trainer::assemble(cfg, task, agent, state, venv)
    }

    /// Resumes from a checkpoint that has its training state. With the envs' snapshots in it
    /// (checkpoints of this build) the run continues exactly: the same episodes, the same metrics
    /// and, for the same config and budget, the same final weights bit for bit as a run that was
    /// never interrupted (any `threads`). Without them (older checkpoints) the envs start fresh
    /// episodes from a seed derived from the update count.
    pub fn resume(ck: Checkpoint) -> Result<Trainer> {
        let state = ck.train.ok_or_else(|| {
            LearnError::Config("checkpoint has no training state to resume".into())
        })?;
        let venv = training_envs(&ck.config, &ck.task, ck.agent.obs_dim(), "checkpoint")?;
        Trainer::assemble(ck.config, ck.task, ck.agent, state, venv)
    }

    fn assemble(
        cfg: Config,
        task: TaskConfig,
        mut agent: Agent,
        mut state: TrainState,
        mut venv: VecEnv,
    ) -> Result<Trainer> {
        agent.norm.training = true;
        let b = cfg.num_envs;
        // The live envs and counters are the trainer's own; `checkpoint` writes them back.
        let (envs, saved) = (state.envs.take(), state.tally.take());
        let obs = match &envs {
            Some(snaps) => venv.restore(snaps)?.to_vec(),
            None => venv
                .reset(Some(
                    cfg.seed.wrapping_add(state.updates.wrapping_mul(7919)),
                ))?
                .to_vec(),
        };
        let fresh = saved.is_none();
        let tally = saved.unwrap_or_default();
        if !fresh && (tally.ep_ret.len() != b || tally.ep_len.len() != b) {
            return Err(LearnError::Config(format!(
                "checkpoint counts episodes of {} envs; the config has {b}",
                tally.ep_ret.len()
            )));
        }
        let buf = RolloutBuffer::new(cfg.horizon, b, agent.obs_dim(), agent.n_params());
        Ok(Trainer {
            clock: RunClock::new(state.steps),
            cfg,
            task,
            agent,
            state,
            venv,
            obs,
            buf,
            eps: EnvEpisodes {
                ret: if fresh { vec![0.0; b] } else { tally.ep_ret },
                len: if fresh { vec![0; b] } else { tally.ep_len },
                window: EpisodeWindow::from_episodes(tally.window),
            },
            episodes: tally.episodes,
            best_rate: if fresh { -1.0 } else { tally.best_rate },
        })
    }

    /// Updates in the whole run.
    pub fn total_updates(&self) -> u64 {
        let per = (self.cfg.horizon * self.cfg.num_envs) as u64;
        self.cfg.total_steps.div_ceil(per).max(1)
    }

    /// The checkpoint of the current state, with the envs' snapshots and the metrics' tally (so a
    /// resume from it continues exactly; see [`Trainer::resume`]). Taken between updates.
    pub fn checkpoint(&self) -> Result<Checkpoint> {
        let mut state = self.state.clone();
        state.envs = Some(self.venv.snapshot()?);
        state.tally = Some(Tally {
            ep_ret: self.eps.ret.clone(),
            ep_len: self.eps.len.clone(),
            window: self.eps.window.episodes().collect(),
            episodes: self.episodes,
            best_rate: self.best_rate,
        });
        Ok(Checkpoint {
            version: VERSION,
            config: self.cfg.clone(),
            task: self.task.clone(),
            agent: self.agent.clone(),
            train: Some(state),
        })
    }

    /// Collects one rollout without updating (the next [`RowTrainer::iterate`] collects its own), and
    /// returns the buffer: for inspecting what the learner stores.
    pub fn collect_rollout(&mut self) -> Result<&RolloutBuffer> {
        self.rollout()?;
        Ok(&self.buf)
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
                // Without `bootstrap_timeouts` every episode end is terminal (baselines' ppo2).
                let cut = trunc && !term && self.cfg.bootstrap_timeouts;
                self.buf.terminated[i] = term || (trunc && !cut);
                self.buf.truncated[i] = cut;
                self.buf.final_values[i] = 0.0;
                if cut {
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
                if self
                    .eps
                    .step(e, r, term || trunc, self.venv.infos()[e].success)
                {
                    self.episodes += 1;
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

    /// The periodic evaluation (`eval_every` env steps; none when 0): on the first update at or
    /// past each multiple of `eval_every`, `periodic_eval_episodes` episodes of the stochastic and
    /// of the greedy policy (normaliser frozen) on the training task with its scripted players,
    /// seeded `seed + 1_000_003 · k` for the k-th evaluation (no training RNG is touched, so a run
    /// trains the same networks with or without it).
    fn periodic_eval(&mut self, m: &mut Metrics) -> Result<()> {
        let steps = self.state.steps;
        let Some(due) = self.clock.eval_due(&self.cfg, steps) else {
            return Ok(());
        };
        let ck = Saved::OnPolicy(Checkpoint {
            version: VERSION,
            config: self.cfg.clone(),
            task: self.task.clone(),
            agent: self.agent.clone(),
            train: None,
        });
        let (n, seed) = (due.episodes, due.seed);
        let sto = ck.evaluate_on(ck.task(), n, seed, false, |_| {})?;
        let gre = ck.evaluate_on(ck.task(), n, seed, true, |_| {})?;
        m.set_eval(&sto, &gre);
        self.clock.eval_done(&self.cfg, steps, due);
        Ok(())
    }

    /// The PPO epochs over the buffer. Each minibatch is cut into [`GRAD_SHARDS`] shards whose
    /// gradients are computed on up to `cfg.threads` threads ([`shard_grads`]) and added in shard
    /// order; the sum, L2, the global clip and Adam follow on the calling thread.
    fn update(&mut self, adv: &[f32], adv_c: &[f32], ret: &[f32], lr: f32) -> Metrics {
        let cfg = self.cfg.clone();
        let n = self.buf.len();
        let (d, p) = (self.agent.obs_dim(), self.agent.n_params());
        let mut idx: Vec<usize> = (0..n).collect();
        let mut ws: Vec<Workspace> = (0..GRAD_SHARDS)
            .map(|_| Workspace::new(&self.agent))
            .collect();
        let mut acc = ShardStats::default();
        let mut grad_norm = 0f64;
        let mut shard_secs = 0f64;
        let mut mbs = 0f64;
        // The previous minibatch's π^d and π^c gradients (for the cosines), reused buffers.
        let mut prev: Option<(Grads, Grads)> = None;
        let (mut cos_d, mut cos_c, mut pairs) = (0f64, 0f64, 0f64);
        let mut mb_data = BatchColumns::default();
        for _ in 0..cfg.epochs {
            self.state.rng.shuffle(&mut idx);
            for mb in idx.chunks(cfg.minibatch) {
                gather_minibatch(
                    &mut mb_data,
                    &self.buf,
                    mb,
                    adv,
                    adv_c,
                    ret,
                    d,
                    p,
                    cfg.norm_adv,
                );
                let m = mb.len();
                let inv = 1.0 / m as f32;
                let per = m.div_ceil(GRAD_SHARDS);
                let agent = &self.agent;
                let shard = |s: usize| mb_data.batch(s * per..((s + 1) * per).min(m), d, p);
                let t_shards = Instant::now();
                let stats = run_shards(&mut ws, cfg.threads, |s, w| {
                    shard_grads(agent, &cfg, &shard(s), inv, w)
                });
                shard_secs += t_shards.elapsed().as_secs_f64();
                for s in &stats {
                    acc.add(s);
                }
                let (first, rest) = ws.split_at_mut(1);
                let [gd, gc, gv] = &mut first[0].g;
                for w in rest.iter() {
                    add_grads(gd, &w.g[0]);
                    add_grads(gc, &w.g[1]);
                    add_grads(gv, &w.g[2]);
                }
                if let Some((pd, pc)) = &prev {
                    cos_d += cosine(pd, gd);
                    cos_c += cosine(pc, gc);
                    pairs += 1.0;
                }
                match &mut prev {
                    Some((pd, pc)) => {
                        copy_grads(pd, gd);
                        copy_grads(pc, gc);
                    }
                    None => prev = Some((gd.clone(), gc.clone())),
                }
                self.agent.pol_d.add_l2(cfg.l2, gd);
                self.agent.pol_c.add_l2(cfg.l2, gc);
                self.agent.val.add_l2(cfg.l2, gv);
                grad_norm += clip_global_norm(&mut [gd, gc, gv], cfg.max_grad_norm as f64);
                mbs += 1.0;
                let [ad, ac_, av] = &mut self.state.adam;
                ad.step(&mut self.agent.pol_d, gd, lr);
                ac_.step(&mut self.agent.pol_c, gc, lr);
                av.step(&mut self.agent.val, gv, lr);
            }
        }
        let s = acc.samples.max(1.0);
        Metrics {
            policy_loss: acc.policy_loss / s,
            value_loss: acc.value_loss / s,
            qd_loss: acc.qd_loss / s,
            entropy: acc.entropy / s,
            approx_kl: acc.approx_kl / s,
            clip_frac: acc.clip_frac / s,
            kl_d: acc.kl_d / s,
            kl_c: acc.kl_c / s,
            active_d: acc.active_d / s,
            active_c: acc.active_c / s,
            cos_d: cos_d / pairs.max(1.0),
            cos_c: cos_c / pairs.max(1.0),
            grad_norm: grad_norm / mbs.max(1.0),
            shard_secs,
            ..Metrics::default()
        }
    }
}

impl RowTrainer for Trainer {
    fn done(&self) -> bool {
        self.state.updates >= self.total_updates()
    }

    /// One rollout and one update; returns the update's metrics.
    fn iterate(&mut self) -> Result<Metrics> {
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
        m.update = self.state.updates;
        m.steps = self.state.steps;
        m.episodes = self.episodes;
        self.eps.window.fill(&mut m);
        m.lr = lr as f64;
        self.periodic_eval(&mut m)?;
        m.eval_secs = self.clock.eval_secs();
        m.secs = self.clock.secs();
        m.steps_per_sec = self.clock.steps_per_sec(self.state.steps, m.secs);
        Ok(m)
    }

    fn save(&mut self, path: &Path, best_rate: f64) -> Result<()> {
        self.best_rate = best_rate;
        Ok(self.checkpoint()?.save(path)?)
    }

    fn after_row(&self) -> (usize, bool) {
        let every = self.cfg.checkpoint_every.max(1);
        (
            self.eps.window.len(),
            self.state.updates.is_multiple_of(every),
        )
    }
}

/// Runs `f(shard, workspace)` for every shard, on the calling thread and up to `threads − 1`
/// scoped helpers that claim shards from a shared counter: a helper the OS has not scheduled yet
/// leaves its shards to the calling thread, so a busy machine costs at most the one-thread time.
/// Which thread computes a shard does not change its result; the results are returned in shard
/// order.
fn run_shards<F>(ws: &mut [Workspace], threads: usize, f: F) -> Vec<ShardStats>
where
    F: Fn(usize, &mut Workspace) -> ShardStats + Sync,
{
    let n = ws.len();
    let helpers = threads.min(n).saturating_sub(1);
    if helpers == 0 {
        return ws.iter_mut().enumerate().map(|(s, w)| f(s, w)).collect();
    }
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<(&mut Workspace, Option<ShardStats>)>> =
        ws.iter_mut().map(|w| Mutex::new((w, None))).collect();
    let work = || {
        loop {
            let s = next.fetch_add(1, Ordering::Relaxed);
            if s >= n {
                break;
            }
            // Each slot is locked by the one thread that claimed it.
            let mut slot = slots[s].lock().unwrap_or_else(|e| e.into_inner());
            let r = f(s, slot.0);
            slot.1 = Some(r);
        }
    };
    std::thread::scope(|scope| {
        let hs: Vec<_> = (0..helpers).map(|_| scope.spawn(work)).collect();
        work();
        for h in hs {
            // A panic on a helper (a bug) is resumed on the calling thread.
            if let Err(e) = h.join() {
                std::panic::resume_unwind(e);
            }
        }
    });
    slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .1
                .unwrap_or_default()
        })
        .collect()
}

/// Per-minibatch advantage normalisation (unbiased std, + 1e-8).
fn normalize_adv(v: &mut [f32]) {
    if v.len() > 1 {
        let mean = v.iter().sum::<f32>() / v.len() as f32;
        let var = v.iter().map(|a| (a - mean) * (a - mean)).sum::<f32>() / (v.len() - 1) as f32;
        let sd = var.sqrt() + 1e-8;
        v.iter_mut().for_each(|a| *a = (*a - mean) / sd);
    }
}

/// Gathers minibatch `mb` of the rollout buffer into contiguous rows of `cols` (advantages
/// normalised over the minibatch when `norm_adv`).
#[expect(clippy::too_many_arguments, reason = "the buffer's columns")]
fn gather_minibatch(
    cols: &mut BatchColumns,
    buf: &RolloutBuffer,
    mb: &[usize],
    adv: &[f32],
    adv_c: &[f32],
    ret: &[f32],
    d: usize,
    p: usize,
    norm_adv: bool,
) {
    cols.obs.clear();
    cols.act_c.clear();
    for &i in mb {
        cols.obs.extend_from_slice(&buf.obs[i * d..(i + 1) * d]);
        cols.act_c.extend_from_slice(&buf.act_c[i * p..(i + 1) * p]);
    }
    let col = |dst: &mut Vec<f32>, src: &[f32]| {
        dst.clear();
        dst.extend(mb.iter().map(|&i| src[i]));
    };
    col(&mut cols.logp_d, &buf.logp_d);
    col(&mut cols.logp_c, &buf.logp_c);
    col(&mut cols.v_old, &buf.values);
    col(&mut cols.adv, adv);
    col(&mut cols.adv_c, adv_c);
    col(&mut cols.ret, ret);
    cols.act_d.clear();
    cols.act_d.extend(mb.iter().map(|&i| buf.act_d[i]));
    if norm_adv {
        normalize_adv(&mut cols.adv);
        normalize_adv(&mut cols.adv_c);
    }
}

/// Where [`train`] put its files.
pub type TrainSummary = RunSummary<Checkpoint>;

/// The leading complete rows of a metrics file whose update (read by `update_of`; the CSV header
/// reads as 0) is at most `updates`: what a resume from update `updates` keeps.
/// A missing file keeps nothing.
fn kept_rows(path: &Path, updates: u64, update_of: impl Fn(&str) -> Option<u64>) -> Result<String> {
    let text = match std::fs::read(path) {
        Ok(b) => String::from_utf8_lossy(&b).into_owned(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(String::new()),
        Err(e) => return Err(io_err(path)(e)),
    };
    let mut end = 0;
    for line in text.split_inclusive('\n') {
        if !line.ends_with('\n') {
            break; // a half row
        }
        match update_of(line.trim_end()) {
            Some(u) if u <= updates => {}
            _ => break,
        }
        end += line.len();
    }
    Ok(text[..end].to_string())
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

/// Evaluates a checkpointed agent on its task with the frozen normaliser
/// ([`Saved::evaluate_on`]).
pub fn evaluate_agent(
    ck: &Checkpoint,
    episodes: u64,
    seed: u64,
    greedy: bool,
    progress: impl FnMut(u64),
) -> Result<EvalReport> {
    Saved::OnPolicy(ck.clone()).evaluate_on(&ck.task, episodes, seed, greedy, progress)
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
    // The run's config and task, sealed with a checksum line (`fsio::seal`): `--config` and
    // `--task` take these files back, and check them.
    let cfg_text = toml::to_string(&trainer.cfg).map_err(|e| LearnError::Config(e.to_string()))?;
    for (name, kind, text) in [
        ("config.toml", "config", cfg_text),
        ("task.toml", "task", trainer.task.to_toml()),
    ] {
        let p = out.join(name);
        crate::fsio::write_atomic(&p, crate::fsio::seal(kind, &text).as_bytes())
            .map_err(|e| io_err(&p)(e.source))?;
    }
    let (csv_path, jsonl_path) = MetricsFiles::paths(out);
    let updates = trainer.state.updates;
    // A resumed run first cuts both metrics files back to the checkpoint's update (rows written
    // after it, by a run killed before its next checkpoint, and a half last row are dropped), so
    // that the files hold each update once, as an uninterrupted run writes them.
    let csv_keep = if updates > 0 {
        kept_rows(&csv_path, updates, |l| {
            if l == Metrics::CSV_HEADER {
                return Some(0);
            }
            l.split(',').next().and_then(|f| f.parse::<u64>().ok())
        })?
    } else {
        String::new()
    };
    let jsonl_keep = if updates > 0 {
        kept_rows(&jsonl_path, updates, |l| {
            serde_json::from_str::<Metrics>(l).ok().map(|m| m.update)
        })?
    } else {
        String::new()
    };
    let header = format!("{}\n", Metrics::CSV_HEADER);
    let csv_keep = match csv_keep.strip_prefix(&header) {
        Some(_) => csv_keep,
        None => header + csv_keep.as_str(),
    };
    for (p, text) in [(&csv_path, &csv_keep), (&jsonl_path, &jsonl_keep)] {
        crate::fsio::write_atomic(p, text.as_bytes()).map_err(|e| io_err(p)(e.source))?;
    }
    let mut files = MetricsFiles::append(csv_path, jsonl_path)?;
    let mut checkpoints = RunCheckpoints::new(out, trainer.best_rate);
    let (last, stopped) = run_rows(&mut trainer, &mut files, &mut checkpoints, &mut progress)?;
    let ck = trainer.checkpoint()?;
    RunSummary::finish(out, &checkpoints, last, stopped, ck, Checkpoint::save)
}
