//! The actor–critic trainer: one env, a replay buffer, one update per step.
//!
//! # How it works
//! [`train`] runs `total_steps` env steps of the task (its `features` is the `--obs` set):
//! the first `warmup` actions are uniform in [−1, 1]ⁿ, then the agent explores (SAC samples;
//! DDPG / TD3 add Gaussian noise; PA-DDPG is ε-greedy with ε annealed linearly from 1 to
//! `eps_end` over `eps_steps` steps after the warm-up). Every transition goes into the replay
//! buffer with `done` = *terminated* (a time-out bootstraps unless `bootstrap_timeouts` is off,
//! PA-DDPG's default, [`discount`]; in `hfo` step mode the next state of a
//! terminal step is `info.final_obs`, the env having moved on to the next episode). After the
//! warm-up each step runs `updates_per_step` updates. Every `log_every` steps one
//! [`Metrics`] row (training success, return and length over the last 100 episodes, mean actor
//! and critic losses, SAC's entropy) goes to `metrics.csv` / `metrics.jsonl`; `latest.json` every
//! `checkpoint_every` steps and at the end, `best.json` at the best 100-episode window (≥ 50
//! episodes). Every draw comes from the config's seed, so a run is reproducible bit for bit.

use std::path::Path;
use std::time::Instant;

use crate::hfo::{Env, StepMode, TaskConfig};
use crate::learn::ac::{AC_VERSION, AcAlgo, AcCheckpoint, AcConfig, AcLearner, obs_scale};
use crate::learn::replay::{ReplayBuffer, Sample, Transition};
use crate::learn::run::{
    EnvEpisodes, LearnError, Metrics, MetricsFiles, Result, RunCheckpoints, RunSummary,
    evaluate_checkpoint, one_learning_agent, start_run_dir,
};
use crate::seed::Rng;

/// What a finished (or stopped) run returns.
pub type AcSummary = RunSummary<AcCheckpoint>;

/// ε of PA-DDPG's ε-greedy at env step `step`.
pub fn epsilon(cfg: &AcConfig, step: u64) -> f64 {
    let t = step.saturating_sub(cfg.warmup) as f64 / cfg.eps_steps.max(1) as f64;
    (1.0 - t * (1.0 - cfg.eps_end)).max(cfg.eps_end)
}

/// The stored discount of a step: 0 after a termination, and after a truncation unless
/// `bootstrap_timeouts` ([`AcConfig::bootstrap_timeouts`]); γ otherwise.
pub fn discount(cfg: &AcConfig, terminated: bool, truncated: bool) -> f32 {
    if terminated || (truncated && !cfg.bootstrap_timeouts) {
        0.0
    } else {
        cfg.gamma
    }
}

/// Trains `cfg` on `task` into `out` (see the module doc). `progress` sees every metrics row and
/// returns false to stop (the latest checkpoint is written first).
pub fn train(
    cfg: AcConfig,
    task: TaskConfig,
    out: &Path,
    mut progress: impl FnMut(&Metrics) -> bool,
) -> Result<AcSummary> {
    cfg.validate().map_err(LearnError::Config)?;
    let mut env = Env::new(task.clone())?;
    one_learning_agent(&task.name, env.agent_ids().len())?;
    let obs_dim = env.obs_dim();
    let mut l = AcLearner::new(cfg.clone(), obs_dim, obs_scale(task.features))
        .map_err(LearnError::Config)?;
    let act_dim = l.agent.act_dim();
    start_run_dir(out, &cfg, &task)?;
    let mut files = MetricsFiles::create(out, false)?;
    let mut checkpoints = RunCheckpoints::new(out, -1.0);

    let mut act_rng = Rng::from_key(cfg.seed ^ 0x005e_edac);
    let mut replay = ReplayBuffer::new(cfg.buffer, obs_dim, act_dim).map_err(LearnError::Config)?;
    let mut batch = Sample::default();
    let (o, _) = env.reset(Some(cfg.seed))?;
    let mut obs = l.agent.scale(o);
    let (mut eps, mut episodes) = (EnvEpisodes::new(1), 0u64);
    let (mut sum_actor, mut n_actor, mut sum_critic, mut sum_ent, mut n_upd) =
        (0.0f64, 0u64, 0.0f64, 0.0f64, 0u64);
    let mut last = Metrics::default();
    let start = Instant::now();
    let mut stopped = false;
    let ckpt = |l: &AcLearner, steps: u64| AcCheckpoint {
        ac_version: AC_VERSION,
        config: cfg.clone(),
        task: task.clone(),
        agent: l.agent.clone(),
        steps,
    };
    let mut steps = 0u64;
    while steps < cfg.total_steps {
        let random = steps < cfg.warmup
            || (cfg.algo == AcAlgo::PaDdpg && act_rng.bernoulli(epsilon(&cfg, steps)));
        let a: Vec<f32> = if random {
            (0..act_dim)
                .map(|_| act_rng.uniform(-1.0, 1.0) as f32)
                .collect()
        } else if cfg.algo == AcAlgo::PaDdpg {
            l.agent.greedy(&obs)
        } else {
            l.agent.explore(&obs, cfg.explore_noise, &mut act_rng)
        };
        let action = l.agent.actions.to_action(&a);
        let st = env.step(&[action])?;
        let (r, term, trunc) = (st.rewards[0], st.terminated, st.truncated);
        let success = st.info.success;
        let end = term || trunc;
        let next_raw: Vec<f32> = match (&st.info.final_obs, end) {
            (Some(f), true) => f[..obs_dim].to_vec(),
            _ => st.obs[..obs_dim].to_vec(),
        };
        let mut following = l.agent.scale(st.obs);
        let next = l.agent.scale(&next_raw);
        if end && task.step_mode == StepMode::Clean {
            let (o, _) = env.reset(None)?;
            following = l.agent.scale(o);
        }
        replay
            .push(&Transition {
                obs: &obs,
                act_d: 0,
                act_c: &a,
                reward: r * cfg.reward_scale,
                discount: discount(&cfg, term, trunc),
                next_obs: &next,
            })
            .map_err(LearnError::Config)?;
        obs = following;
        steps += 1;
        if eps.step(0, r, end, success) {
            episodes += 1;
        }
        if steps > cfg.warmup {
            for _ in 0..cfg.updates_per_step {
                replay
                    .sample(cfg.batch, &mut l.rng, &mut batch)
                    .map_err(LearnError::Config)?;
                let s = l.update(&batch);
                sum_critic += s.critic_loss;
                if s.actor_loss.is_finite() {
                    sum_actor += s.actor_loss;
                    n_actor += 1;
                }
                sum_ent += s.entropy;
                n_upd += 1;
            }
        }
        if steps.is_multiple_of(cfg.log_every.max(1)) || steps == cfg.total_steps {
            let secs = start.elapsed().as_secs_f64();
            last = Metrics {
                update: l.updates,
                steps,
                episodes,
                policy_loss: sum_actor / n_actor.max(1) as f64,
                value_loss: sum_critic / n_upd.max(1) as f64,
                entropy: sum_ent / n_upd.max(1) as f64,
                lr: f64::from(cfg.lr_actor),
                steps_per_sec: steps as f64 / secs.max(1e-9),
                secs,
                ..Metrics::default()
            };
            eps.window.fill(&mut last);
            (sum_actor, n_actor, sum_critic, sum_ent, n_upd) = (0.0, 0, 0.0, 0.0, 0);
            files.write(&last)?;
            let keep_going = checkpoints.after_row(
                &last,
                eps.window.len(),
                steps.is_multiple_of(cfg.checkpoint_every.max(1)),
                &mut progress,
                |path, _| Ok(ckpt(&l, steps).save(path)?),
            )?;
            if !keep_going {
                stopped = true;
                break;
            }
        }
    }
    let ck = ckpt(&l, steps);
    RunSummary::finish(out, &checkpoints, last, stopped, ck, AcCheckpoint::save)
}

/// Evaluates a checkpoint on `task` (greedy: the deterministic action; else the training
/// exploration) with [`crate::agents::evaluate`].
pub fn evaluate_ac(
    ck: &AcCheckpoint,
    task: &TaskConfig,
    episodes: u64,
    seed: u64,
    greedy: bool,
    progress: impl FnMut(u64),
) -> Result<crate::agents::EvalReport> {
    let mut p = super::AcPolicy {
        agent: ck.agent.clone(),
        greedy,
        noise: ck.config.explore_noise,
    };
    let name = format!("{}-checkpoint", ck.config.algo.name());
    let obs_dim = ck.agent.obs_dim();
    evaluate_checkpoint(task, obs_dim, &mut p, &name, episodes, seed, progress)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pa_ddpg_ends_the_return_at_a_time_out_the_others_bootstrap() {
        // Issue 14: PA-DDPG's greedy policy sat kicking the air until the untouched limit with
        // Q ≈ 0.6 for a zero reward, the time-out bootstrapping that loop's value from itself.
        let pa = AcConfig::thesis(AcAlgo::PaDdpg);
        assert_eq!(discount(&pa, false, true), 0.0);
        assert_eq!(discount(&pa, true, false), 0.0);
        assert_eq!(discount(&pa, false, false), pa.gamma);
        for algo in [AcAlgo::Ddpg, AcAlgo::Td3, AcAlgo::Sac] {
            let c = AcConfig::thesis(algo);
            assert_eq!(discount(&c, false, true), c.gamma);
            assert_eq!(discount(&c, true, false), 0.0);
        }
    }

    #[test]
    fn epsilon_anneals_linearly_after_the_warmup() {
        let cfg = AcConfig {
            warmup: 100,
            eps_steps: 1000,
            eps_end: 0.1,
            ..AcConfig::thesis(AcAlgo::PaDdpg)
        };
        assert_eq!(epsilon(&cfg, 0), 1.0);
        assert_eq!(epsilon(&cfg, 100), 1.0);
        assert!((epsilon(&cfg, 600) - 0.55).abs() < 1e-12);
        assert_eq!(epsilon(&cfg, 5000), 0.1);
    }
}
