//! `halffield eval`: a built-in policy or a trained checkpoint, over N episodes (the papers'
//! protocol: success rate with a Wilson 95 % interval, steps to goal, status counts).

use std::path::PathBuf;

use anyhow::{Result, bail};
use indicatif::ProgressBar;

use crate::util::{bar, load_task, policy, print_eval};
use halffield::agents::evaluate;
use halffield::hfo::{Env, StepMode};

/// The arguments of `halffield eval`.
#[derive(clap::Args)]
pub struct EvalArgs {
    /// Task preset (see `halffield tasks`) or a TOML file [default: empty-goal; with
    /// `--checkpoint`: the task it was trained on].
    #[arg(long)]
    pub task: Option<String>,
    /// Built-in policy: random, noop, chase, chase-corner, shoot-move, dribble-shoot, dribbleto-kickto, handcoded.
    #[arg(long, default_value = "chase")]
    pub policy: String,
    /// Episodes.
    #[arg(long, default_value_t = 1000)]
    pub episodes: u64,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Step semantics: hfo or clean.
    #[arg(long)]
    pub step_mode: Option<String>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Evaluate a trained agent from this checkpoint (`train`'s latest.json / best.json) on
    /// the task it was trained on, instead of `--policy` (needs the `learn` feature).
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// With `--checkpoint`: act greedily (mode of the policy) instead of sampling.
    #[arg(long)]
    pub greedy: bool,
}

/// Runs `halffield eval`.
pub fn run(a: EvalArgs) -> Result<()> {
    match a.checkpoint {
        #[cfg(feature = "learn")]
        Some(ck) => crate::learning::eval(
            &ck,
            a.task.as_deref().map(load_task).transpose()?,
            a.episodes,
            a.seed,
            a.greedy,
            a.json,
        ),
        #[cfg(not(feature = "learn"))]
        Some(_) => bail!(
            "`eval --checkpoint` needs the learning module: build with `--features learn` (cargo run --release --features learn -- eval --checkpoint …)"
        ),
        None => cmd_eval(
            a.task.as_deref().unwrap_or("empty-goal"),
            &a.policy,
            a.episodes,
            a.seed,
            a.step_mode,
            a.json,
        ),
    }
}

pub fn cmd_eval(
    task: &str,
    policy_name: &str,
    episodes: u64,
    seed: u64,
    step_mode: Option<String>,
    json: bool,
) -> Result<()> {
    if episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let mut t = load_task(task)?;
    if let Some(m) = step_mode {
        t.step_mode = match m.as_str() {
            "hfo" => StepMode::Hfo,
            "clean" => StepMode::Clean,
            other => bail!("unknown step mode `{other}` (hfo or clean)"),
        };
    }
    let mut p = policy(policy_name)?;
    let mut env = Env::new(t)?;
    let pb = if json {
        ProgressBar::hidden()
    } else {
        bar(episodes, "episodes")
    };
    let r = evaluate(&mut env, p.as_mut(), policy_name, episodes, seed, |n| {
        pb.set_position(n)
    })?;
    pb.finish_and_clear();
    if json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print_eval(&r);
    }
    Ok(())
}
