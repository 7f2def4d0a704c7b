//! The evaluation protocol of the papers: N episodes, success rate with a Wilson 95 % interval,
//! average steps to goal over the goal episodes, status counts.
//!
//! # How it works
//! [`evaluate`] resets the env with the seed, then steps the policy until N episodes have ended
//! (an episode ends when `terminated` or `truncated` is set, in either step mode), counting each
//! episode's agent steps and final status. "Steps to goal" is the mean length, in agent steps, of
//! the successful episodes, as seed 000 reports it.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::agents::{Controls, Policy, rollout};
use crate::hfo::{Env, EnvError, Status};
use crate::stats::wilson95;

/// Results of an evaluation (the fields `halffield eval --json` prints).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// Task name.
    pub task: String,
    /// Policy name.
    pub policy: String,
    /// Root seed.
    pub seed: u64,
    /// Episodes run.
    pub episodes: u64,
    /// Successful episodes (goals, or the task's success rule).
    pub goals: u64,
    /// goals / episodes.
    pub success_rate: f64,
    /// Wilson 95 % interval of the success rate.
    pub wilson95: [f64; 2],
    /// Mean length of the successful episodes, agent steps (0 if none).
    pub avg_steps_to_goal: f64,
    /// Mean length of all episodes, agent steps.
    pub avg_episode_steps: f64,
    /// Episodes by final status (HFO names).
    pub status_counts: BTreeMap<String, u64>,
    /// Agent steps per second of wall time (policy + env).
    pub steps_per_second: f64,
}

/// Runs `episodes` episodes of `policy` (controlling agent 0; other agents, if any, NOOP) through
/// the [`crate::agents::rollout`] loop, calling `progress` with the number of episodes ended.
pub fn evaluate(
    env: &mut Env,
    policy: &mut dyn Policy,
    policy_name: &str,
    episodes: u64,
    seed: u64,
    mut progress: impl FnMut(u64),
) -> Result<EvalReport, EnvError> {
    let (mut done, mut goals, mut steps_total, mut goal_steps, mut total_steps) =
        (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut counts: BTreeMap<String, u64> = Status::ALL
        .iter()
        .filter(|s| s.is_terminal())
        .map(|s| (s.hfo_name().to_string(), 0))
        .collect();
    counts.insert("TASK_SUCCESS".into(), 0);
    let t0 = Instant::now();
    rollout(
        env,
        policy,
        Controls::FirstAgent,
        episodes,
        seed,
        false,
        |v| {
            total_steps += 1;
            if v.done() {
                done += 1;
                steps_total += v.episode_step;
                if v.info.success {
                    goals += 1;
                    goal_steps += v.episode_step;
                }
                let key = if v.info.status.is_terminal() {
                    v.info.status.hfo_name()
                } else {
                    "TASK_SUCCESS"
                };
                *counts.entry(key.to_string()).or_insert(0) += 1;
                progress(done);
            }
        },
    )?;
    counts.retain(|k, v| *v > 0 || k != "TASK_SUCCESS");
    let secs = t0.elapsed().as_secs_f64().max(1e-9);
    Ok(EvalReport {
        task: env.task().name.clone(),
        policy: policy_name.to_string(),
        seed,
        episodes: done,
        goals,
        success_rate: if done > 0 {
            goals as f64 / done as f64
        } else {
            0.0
        },
        wilson95: wilson95(goals, done),
        avg_steps_to_goal: if goals > 0 {
            goal_steps as f64 / goals as f64
        } else {
            0.0
        },
        avg_episode_steps: if done > 0 {
            steps_total as f64 / done as f64
        } else {
            0.0
        },
        status_counts: counts,
        steps_per_second: total_steps as f64 / secs,
    })
}
