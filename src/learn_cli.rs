//! `halffield train` and `halffield eval --checkpoint` (the `learn` feature).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};

use halffield::hfo::TaskConfig;
use halffield::learn::checkpoint::Checkpoint;
use halffield::learn::train::{Trainer, evaluate_agent, train as run_train};
use halffield::learn::{Algo, Config};

static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_sigint(_: libc::c_int) {
    STOP.store(true, std::sync::atomic::Ordering::SeqCst);
    // A second Ctrl-C kills the process as usual.
    // SAFETY: `signal` is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, libc::SIG_DFL);
    }
}

/// First Ctrl-C: finish the current update, write `latest.json`, exit.
fn catch_ctrl_c() {
    #[cfg(unix)]
    // SAFETY: installs a handler that only stores an atomic and resets the disposition.
    unsafe {
        libc::signal(
            libc::SIGINT,
            on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t,
        );
    }
}

/// Parsed `train` flags.
pub struct TrainArgs {
    pub algo: String,
    pub task: TaskConfig,
    pub steps: Option<u64>,
    pub seed: Option<u64>,
    pub preset: String,
    pub config: Option<PathBuf>,
    pub resume: Option<PathBuf>,
    pub out: PathBuf,
}

fn config(a: &TrainArgs) -> Result<Config> {
    let algo = Algo::parse(&a.algo).ok_or_else(|| {
        anyhow::anyhow!(
            "unknown algorithm `{}`: use one of {}",
            a.algo,
            Algo::NAMES.join(", ")
        )
    })?;
    let mut cfg = Config::preset(&a.preset, algo)
        .ok_or_else(|| anyhow::anyhow!("unknown preset `{}`: use fast or paper", a.preset))?;
    if let Some(p) = &a.config {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        // Keys in the file override the preset; unknown keys are an error.
        let mut base = toml::Table::try_from(&cfg)?;
        let over: toml::Table = toml::from_str(&text)
            .map_err(|e| anyhow::anyhow!("invalid config {}: {e}", p.display()))?;
        for (k, v) in over {
            base.insert(k, v);
        }
        cfg = base
            .try_into()
            .map_err(|e| anyhow::anyhow!("invalid config {}: {e}", p.display()))?;
        if a.algo != "ha-ppo" {
            cfg.algo = algo;
        }
    }
    if let Some(s) = a.steps {
        cfg.total_steps = s;
    }
    if let Some(s) = a.seed {
        cfg.seed = s;
    }
    cfg.validate()
        .map_err(|e| anyhow::anyhow!("invalid config: {e}"))?;
    Ok(cfg)
}

pub fn train(a: TrainArgs) -> Result<()> {
    let trainer = match &a.resume {
        Some(p) => {
            let mut ck = Checkpoint::load(p)?;
            if let Some(s) = a.steps {
                ck.config.total_steps = s;
            }
            Trainer::resume(ck)?
        }
        None => Trainer::new(config(&a)?, a.task.clone())?,
    };
    let total = trainer.cfg.total_steps;
    println!(
        "training {} on {} for {} steps (seed {}, lr {}, {} envs × {} horizon) → {}",
        trainer.cfg.algo.name(),
        trainer.task.name,
        total,
        trainer.cfg.seed,
        trainer.cfg.lr,
        trainer.cfg.num_envs,
        trainer.cfg.horizon,
        a.out.display()
    );
    let pb = ProgressBar::new(total);
    pb.set_style(
        ProgressStyle::with_template(
            "{spinner} [{bar:30}] {pos}/{len} steps ({elapsed}, eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    catch_ctrl_c();
    let s = run_train(trainer, &a.out, |m| {
        pb.set_position(m.steps);
        pb.set_message(format!(
            "{:.0} steps/s  success {:.2}  return {:.2}  ep len {:.0}",
            m.steps_per_sec, m.success_rate, m.ep_return, m.ep_len
        ));
        !STOP.load(std::sync::atomic::Ordering::SeqCst)
    })?;
    pb.finish_and_clear();
    if s.stopped {
        println!(
            "interrupted at {} steps: resumable checkpoint {} (halffield train --resume {} --out {})",
            s.last.steps,
            s.out.join("latest.json").display(),
            s.out.join("latest.json").display(),
            s.out.display()
        );
        return Ok(());
    }
    let m = &s.last;
    println!(
        "done: {} steps in {:.1} s ({:.0} steps/s); last 100 training episodes: success {:.3}, return {:.3}",
        m.steps, m.secs, m.steps_per_sec, m.success_rate, m.ep_return
    );
    if let Some(r) = &s.eval {
        println!(
            "evaluation ({} episodes, stochastic): success {:.4} wilson95 [{:.4}, {:.4}], avg steps to goal {:.1}",
            r.episodes, r.success_rate, r.wilson95[0], r.wilson95[1], r.avg_steps_to_goal
        );
    }
    println!(
        "files in {}: config.toml task.toml metrics.csv metrics.jsonl latest.json best.json eval.json",
        s.out.display()
    );
    Ok(())
}

pub fn eval(path: &Path, episodes: u64, seed: u64, greedy: bool, json: bool) -> Result<()> {
    if episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let ck = Checkpoint::load(path)?;
    let pb = if json {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(episodes)
    };
    let r = evaluate_agent(&ck, episodes, seed, greedy, |n| pb.set_position(n))?;
    pb.finish_and_clear();
    if json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "checkpoint {} ({} steps trained)",
            path.display(),
            ck.train.as_ref().map(|t| t.steps).unwrap_or(0)
        );
        crate::print_eval(&r);
    }
    Ok(())
}
