//! Learning: PPO, H-PPO, PAPPO and HA-PPO (seed 000) on HFO's parameterized action space, as a
//! consumer of the public `hfo` API (VecEnv, ActionSpec, TaskConfig).
//!
//! # How it works
//! A run ([`train::train`]) repeats one *update* until `total_steps` env steps are spent:
//! 1. **Rollout.** `num_envs` envs of the task (a [`VecEnv`](crate::hfo::VecEnv) with the
//!    Agent2D-like scripted players, stepped on `max(env_threads, threads)` threads) advance
//!    `horizon` steps. Each step the raw observations update the running normaliser
//!    ([`normalize`]), the [`agent`]'s three networks act on the normalised batch: π^d samples
//!    the discrete action (softmax), π^c the parameters of every slot (Gaussians with tanh mean
//!    and softplus std, [`dist`]), V(s) and the Q^d(s, ·) head are recorded with both log-probs
//!    in the [`buffer`]. An episode cut by the time limit is bootstrapped from V(final obs)
//!    (`bootstrap_timeouts`, the default) or stored as terminal (as baselines' ppo2).
//! 2. **Advantages.** [`gae`] gives Â and the λ-returns (terminated vs truncated apart); HA-PPO
//!    also forms Â^c = Â + V − Q^d for the parameter policy ([`happo`]).
//! 3. **Epochs.** `epochs` passes over the buffer in shuffled minibatches. Per minibatch the
//!    advantages are normalised, and the assembled loss ([`loss`]: the algorithm's clipped policy
//!    objective from [`ppo`], [`hppo`], [`pappo`] or [`happo`], the value and Q^d losses, the
//!    entropy bonus, L2) is differentiated by hand through the distribution and the MLPs
//!    ([`nn`]). The minibatch is cut into [`loss::GRAD_SHARDS`] shards whose gradients are
//!    computed on up to `threads` threads and added in shard order; one global grad-norm clip
//!    over the three networks, then one Adam step each with the (annealed) learning rate.
//! 4. **Logging.** One row of [`train::Metrics`] per update (`metrics.csv`, `metrics.jsonl`;
//!    every `eval_every` steps also a periodic evaluation of the stochastic and the greedy
//!    policy), `latest.json` / `best.json` checkpoints ([`checkpoint`]; resumable), and at the
//!    end `halffield train` writes the run report (evaluation, curve, heatmap, video, `report.md`).
//!
//! Every random draw comes from the run's seed through named streams, the shard count does not
//! depend on the thread count, and the env results do not either, so a run is bit-identical for
//! a given seed on any `threads` (`tests/cli/learn_smoke.rs`). The gradients are checked against
//! finite differences of the whole assembled loss of every algorithm (`tests/cli/learn_grad.rs`).
//! The tensor library is our own (hand-written MLPs on `matrixmultiply`'s sgemm); the
//! measurement behind that choice (against burn and candle) is in `docs/learn_bench.md`.
//!
//! # Layout (cleanrl-style: one file per algorithm)
//! - [`nn`]: MLP, backward, Adam, orthogonal init, global grad-norm clipping.
//! - [`dist`]: the parameterized distribution (softmax + tanh-mean / softplus-std Gaussians).
//! - [`loss`]: the assembled loss of a minibatch shard and its gradients.
//! - [`buffer`], [`gae`]: rollout buffer `[T][B]` and GAE (terminated vs truncated).
//! - [`normalize`]: running observation normalisation.
//! - [`ppo`], [`hppo`], [`pappo`], [`happo`]: the per-sample objectives.
//! - [`agent`]: networks + normaliser; acting; the `agents::Policy` adapter for evaluation.
//! - [`train`]: the trainer loop, metrics, checkpoints.
//! - [`ac`]: the off-policy actor–critic learners (DDPG, TD3, SAC with the thesis' ψ; PA-DDPG),
//!   one file each, on their replay buffer, Polyak targets and input gradients.

pub mod ac;
pub mod agent;
pub mod buffer;
pub mod checkpoint;
pub mod dist;
pub mod gae;
pub mod happo;
pub mod hppo;
pub mod loss;
pub mod nn;
pub mod normalize;
pub mod pappo;
pub mod ppo;
pub mod train;

use serde::{Deserialize, Serialize};

pub use ppo::ValueLoss;

/// The algorithms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algo {
    /// PPO on the joint parameterized action (one ratio, one advantage).
    Ppo,
    /// H-PPO: separate clipped objectives for the two policies, shared advantage.
    HPpo,
    /// PAPPO: the integrated objective of seed 000 eq. 5.
    Pappo,
    /// HA-PPO: PAPPO's policies with the hierarchical advantage and the Q^d head.
    HaPpo,
}

impl Algo {
    /// Every algorithm's CLI name.
    pub const NAMES: [&'static str; 4] = ["ppo", "h-ppo", "pappo", "ha-ppo"];

    /// Parses a CLI name.
    pub fn parse(s: &str) -> Option<Algo> {
        Some(match s {
            "ppo" => Algo::Ppo,
            "h-ppo" | "hppo" => Algo::HPpo,
            "pappo" => Algo::Pappo,
            "ha-ppo" | "happo" => Algo::HaPpo,
            _ => return None,
        })
    }

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Algo::Ppo => "ppo",
            Algo::HPpo => "h-ppo",
            Algo::Pappo => "pappo",
            Algo::HaPpo => "ha-ppo",
        }
    }
}

/// PAPPO's clip form.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PappoClip {
    /// Seed 000 eq. 5 as printed: `min(r^d r^c A, clip(r^d) A, clip(r^c) A)` (`"printed"`; the
    /// older name `"eq5"` is still read). It barely learns: see [`pappo`].
    #[serde(rename = "printed", alias = "eq5")]
    Eq5,
    /// The default: `min(r^d r^c A, clip(r^d) r^c A, r^d clip(r^c) A)` (see
    /// [`pappo::policy_loss_factored`]).
    #[default]
    Factored,
}

/// Training configuration (TOML; fields not given keep [`Config::default`], the fast preset).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Algorithm.
    pub algo: Algo,
    /// Total env steps (over all envs).
    pub total_steps: u64,
    /// Root seed (networks, sampling, envs).
    pub seed: u64,
    /// Hidden layer widths of each network.
    pub hidden: Vec<usize>,
    /// Adam learning rate (annealed linearly to 0 when `anneal_lr`).
    pub lr: f32,
    /// Linear learning-rate annealing.
    pub anneal_lr: bool,
    /// Parallel envs ("workers").
    pub num_envs: usize,
    /// Env-step threads (more than 1 needs the `parallel` feature); the VecEnv gets
    /// `max(env_threads, threads)`.
    pub env_threads: usize,
    /// Threads of the whole trainer (`train --threads N`): the rollout's env steps and each
    /// minibatch's gradient shards. Results are bit-identical for any value (the shard count is
    /// fixed, [`loss::GRAD_SHARDS`]); values above [`loss::GRAD_SHARDS`] only help the env steps.
    pub threads: usize,
    /// Rollout horizon per env.
    pub horizon: usize,
    /// Minibatch size.
    pub minibatch: usize,
    /// Epochs over each rollout.
    pub epochs: usize,
    /// Discount γ.
    pub gamma: f32,
    /// GAE λ.
    pub gae_lambda: f32,
    /// Clip range ε.
    pub clip: f32,
    /// Value loss form.
    pub value_loss: ValueLoss,
    /// Value loss weight c1.
    pub vf_coef: f32,
    /// Q^d loss weight c2 (HA-PPO).
    pub qd_coef: f32,
    /// Entropy bonus weight.
    pub ent_coef: f32,
    /// Global gradient-norm clip.
    pub max_grad_norm: f32,
    /// L2 regularisation c3 (Σ w² over every network's weights).
    pub l2: f32,
    /// Per-minibatch advantage normalisation.
    pub norm_adv: bool,
    /// Running observation normalisation.
    pub norm_obs: bool,
    /// Bootstrap episodes cut by the time limit from V(final observation) (true, the default), or
    /// treat every episode end as terminal (false, as OpenAI baselines' ppo2, which seed 000 used).
    pub bootstrap_timeouts: bool,
    /// Reward multiplier applied before storing.
    pub reward_scale: f32,
    /// Initial Gaussian std (unit parameter space).
    pub init_std: f32,
    /// PAPPO's clip form (only used by `pappo`).
    pub pappo_clip: PappoClip,
    /// Episodes of the final evaluation (0 = none, and no report).
    pub eval_episodes: u64,
    /// Also evaluate the greedy policy (`eval-greedy.json`).
    pub eval_greedy: bool,
    /// Episodes of the final policy in the report's heatmap (0 = no heatmap).
    pub report_heatmap_episodes: u64,
    /// Episodes of the final policy in the report's video (0 = no video).
    pub report_video_episodes: u64,
    /// Write `latest.json` every this many updates.
    pub checkpoint_every: u64,
    /// Evaluate the current policy every this many env steps during training (0 = never): the
    /// first update at or past each multiple runs `periodic_eval_episodes` episodes of the
    /// stochastic and of the greedy policy, written to that update's row of `metrics.csv` and
    /// `metrics.jsonl` (`eval_success`, `eval_greedy_success`, their steps to goal).
    pub eval_every: u64,
    /// Episodes of each periodic evaluation.
    pub periodic_eval_episodes: u64,
}

impl Default for Config {
    /// The fast preset, tuned for minutes-scale training on 2 cores: learning rate 3e-4 (Table V's
    /// 2e-5 needs millions of steps), rollouts of 16 × 128, minibatch 256, 4 epochs, [128, 128]
    /// networks; Table V's γ, λ, ε, c1, c2, grad clip and c3 otherwise.
    fn default() -> Config {
        Config {
            algo: Algo::HaPpo,
            total_steps: 1_000_000,
            seed: 0,
            hidden: vec![128, 128],
            lr: 3e-4,
            anneal_lr: true,
            num_envs: 16,
            env_threads: 1,
            threads: 1,
            horizon: 128,
            minibatch: 256,
            epochs: 4,
            gamma: 0.99,
            gae_lambda: 0.9,
            clip: 0.2,
            value_loss: ValueLoss::Mse,
            vf_coef: 0.5,
            qd_coef: 0.5,
            ent_coef: 1e-3,
            max_grad_norm: 0.5,
            l2: 5e-5,
            norm_adv: true,
            norm_obs: true,
            bootstrap_timeouts: true,
            reward_scale: 1.0,
            init_std: 0.5,
            pappo_clip: PappoClip::Factored,
            eval_episodes: 1000,
            eval_greedy: false,
            report_heatmap_episodes: 200,
            report_video_episodes: 3,
            checkpoint_every: 10,
            eval_every: 0,
            periodic_eval_episodes: 100,
        }
    }
}

impl Config {
    /// The fast default with `algo`.
    pub fn fast(algo: Algo) -> Config {
        Config {
            algo,
            ..Config::default()
        }
    }

    /// Seed 000 Table V: learning rate 2e-5, 16 workers, minibatch 64, horizon 512, c1 = c2 = 0.5,
    /// γ 0.99, λ 0.9, ε 0.2, global grad-norm clip 0.5, c3 5e-5, per-minibatch advantage
    /// normalisation on. Not in the table (OpenAI baselines ppo2 defaults, which the paper followed):
    /// 4 epochs, no entropy bonus, no LR annealing; hidden [256, 256] (assumed); 5M steps (1v0 budget).
    pub fn paper(algo: Algo) -> Config {
        Config {
            algo,
            total_steps: 5_000_000,
            hidden: vec![256, 256],
            lr: 2e-5,
            anneal_lr: false,
            num_envs: 16,
            horizon: 512,
            minibatch: 64,
            epochs: 4,
            gae_lambda: 0.9,
            ent_coef: 0.0,
            ..Config::default()
        }
    }

    /// A named preset: `fast` or `paper`.
    pub fn preset(name: &str, algo: Algo) -> Option<Config> {
        match name {
            "fast" => Some(Config::fast(algo)),
            "paper" => Some(Config::paper(algo)),
            _ => None,
        }
    }

    /// Checks the values.
    pub fn validate(&self) -> Result<(), String> {
        if self.num_envs == 0 || self.horizon == 0 || self.minibatch == 0 || self.epochs == 0 {
            return Err("num_envs, horizon, minibatch and epochs must be at least 1".into());
        }
        if self.threads == 0 || self.env_threads == 0 {
            return Err("threads and env_threads must be at least 1".into());
        }
        if self.eval_every > 0 && self.periodic_eval_episodes == 0 {
            return Err("periodic_eval_episodes must be at least 1 when eval_every is set".into());
        }
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err("hidden must list at least one non-zero width".into());
        }
        if !(self.lr > 0.0 && self.lr.is_finite()) {
            return Err(format!("lr must be positive, got {}", self.lr));
        }
        if !(0.0..=1.0).contains(&self.gamma) || !(0.0..=1.0).contains(&self.gae_lambda) {
            return Err("gamma and gae_lambda must be in [0, 1]".into());
        }
        if !(self.clip > 0.0) || !(self.init_std > 0.0) {
            return Err("clip and init_std must be positive".into());
        }
        Ok(())
    }
}
