//! `halffield train`, the main job, `halffield eval --checkpoint` and `halffield curves` (the
//! `learn` feature): training with a progress bar and Ctrl-C handling, then the run report.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use indicatif::ProgressBar;

use halffield::hfo::TaskConfig;
use halffield::learn::ac::AcCheckpoint;
use halffield::learn::ac::trainer::evaluate_ac;
use halffield::learn::checkpoint::Checkpoint;
use halffield::learn::offpolicy::{OffSummary, OffTrainer, Saved, train_off};
use halffield::learn::run::RunSummary;
use halffield::learn::train::{TrainSummary, Trainer, train as run_train};
use halffield::learn::{ActionSpace, Algo, Config, ObsSet};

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

/// First Ctrl-C (SIGINT): finish the current update, write `latest.json` (a checkpoint at that
/// update boundary, envs included), print the resume command and exit with status 130 (128 +
/// SIGINT, the shell's convention). A second Ctrl-C kills at once, as SIGKILL would.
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

use crate::report::{Report, write_report};
use crate::train::TrainArgs;

/// The run's config: the preset, then the `--config` file's keys, then the explicit flags
/// (`--algo`, `--threads`, `--steps`, `--seed`), each layer over the one before.
pub fn config(a: &TrainArgs) -> Result<Config> {
    let parse = |name: &str| {
        Algo::parse(name).ok_or_else(|| {
            anyhow::anyhow!(
                "unknown algorithm `{name}`: use one of {}",
                Algo::NAMES.join(", ")
            )
        })
    };
    let flag_algo = a.algo.as_deref().map(parse).transpose()?;
    let mut cfg = Config::preset(&a.preset, flag_algo.unwrap_or(Algo::HaPpo))
        .ok_or_else(|| anyhow::anyhow!("unknown preset `{}`: use fast or paper", a.preset))?;
    if let Some(p) = &a.config {
        cfg = crate::util::overlay_config(&cfg, p)?;
    }
    if let Some(algo) = flag_algo {
        if algo.is_off_policy() != cfg.algo.is_off_policy() {
            // The preset of the other family: start from this algorithm's own.
            let file = cfg.clone();
            cfg = Config::preset(&a.preset, algo).unwrap_or(file);
        }
        cfg.algo = algo;
    }
    if let Some(s) = &a.action_space {
        cfg.off.action_space = ActionSpace::parse(s).ok_or_else(|| {
            anyhow::anyhow!(
                "unknown action space `{s}`: use low, high, directional-dash, complete-dash, mid or mid-high"
            )
        })?;
    }
    if let Some(o) = obs_set(a)? {
        cfg.off.obs = o;
    }
    if let Some(t) = a.threads {
        cfg.threads = t;
    }
    a.override_budget(&mut cfg.total_steps, &mut cfg.seed);
    cfg.validate()
        .map_err(|e| anyhow::anyhow!("invalid config: {e}"))?;
    Ok(cfg)
}

/// `--obs`, parsed (the one observation-set name list of every learner).
fn obs_set(a: &TrainArgs) -> Result<Option<ObsSet>> {
    a.obs
        .as_deref()
        .map(|s| {
            ObsSet::parse(s).ok_or_else(|| {
                anyhow::anyhow!(
                    "unknown observation set `{s}`: use task, low, high, gtb, btg or bgopp"
                )
            })
        })
        .transpose()
}

/// A resumed run's config with `--steps` (a raised budget) and `--threads` over it.
fn resume_overrides(a: &TrainArgs, cfg: &mut Config) -> Result<()> {
    if let Some(s) = a.steps {
        cfg.total_steps = s;
    }
    if let Some(t) = a.threads {
        if t == 0 {
            bail!("--threads must be at least 1");
        }
        cfg.threads = t;
    }
    Ok(())
}

/// Runs `halffield train`; `Ok(true)` when Ctrl-C stopped it (after writing `latest.json`).
pub fn train(a: TrainArgs) -> Result<bool> {
    if let Some(algo) = a
        .algo
        .as_deref()
        .and_then(halffield::learn::ac::AcAlgo::parse)
    {
        // DDPG, TD3, SAC, PA-DDPG: `learn::ac` (the thesis' ψ and observation sets).
        let mut task = crate::util::load_task(&a.task)?;
        if let Some(f) = obs_set(&a)?.and_then(ObsSet::features) {
            task.features = f;
        }
        return crate::ac::train(&a, algo, task).map(|()| false);
    }
    let off = match &a.resume {
        Some(p) => matches!(Saved::load(p)?, Saved::OffPolicy(_)),
        None => config(&a)?.algo.is_off_policy(),
    };
    if off {
        return train_off_policy(a);
    }
    let trainer = match &a.resume {
        Some(p) => {
            let mut ck = Checkpoint::load(p)?;
            resume_overrides(&a, &mut ck.config)?;
            Trainer::resume(ck)?
        }
        None => Trainer::new(config(&a)?, crate::util::load_task(&a.task)?)?,
    };
    let s = train_with_progress(trainer, &a.out)?;
    print_summary(&s.0, s.1.as_ref());
    Ok(s.0.stopped)
}

/// `train` for the off-policy learners: [`OffTrainer`] with a progress bar and Ctrl-C
/// handling, then the same run report as the PPO family.
fn train_off_policy(a: TrainArgs) -> Result<bool> {
    let trainer = match &a.resume {
        Some(p) => {
            let Saved::OffPolicy(mut ck) = Saved::load(p)? else {
                bail!("{} is not an off-policy checkpoint", p.display());
            };
            resume_overrides(&a, &mut ck.config)?;
            OffTrainer::resume(ck)?
        }
        None => OffTrainer::new(config(&a)?, crate::util::load_task(&a.task)?)?,
    };
    let total = trainer.cfg.total_steps;
    let o = &trainer.cfg.off;
    let detail = format!(
        "{} env(s), replay {}, batch {}, one update per {} env steps after {} warm-up steps, ε {} → {} over {} steps, {} actions",
        trainer.cfg.num_envs,
        o.buffer_size,
        o.batch_size,
        o.train_freq,
        o.learning_starts,
        o.eps_start,
        o.eps_end,
        o.eps_steps,
        o.action_space.name(),
    );
    announce(&trainer.cfg, &trainer.task.name, &detail, &a.out);
    let pb = crate::util::train_bar(total);
    catch_ctrl_c();
    let s: OffSummary = train_off(trainer, &a.out, |m| {
        pb.set_position(m.steps);
        pb.set_message(format!(
            "{:.0} steps/s  success {:.2}  return {:.2}  ε {:.2}  Q {:.2}",
            m.steps_per_sec, m.success_rate, m.ep_return, m.epsilon, m.q_mean
        ));
        !STOP.load(std::sync::atomic::Ordering::SeqCst)
    })?;
    pb.set_message("evaluating and writing the report".to_string());
    let report = if s.checkpoint.config.eval_episodes > 0 && !s.stopped {
        Some(write_report(
            &a.out,
            &Saved::OffPolicy(s.checkpoint.clone()),
        )?)
    } else {
        None
    };
    pb.finish_and_clear();
    print_summary(&s, report.as_ref());
    Ok(s.stopped)
}

/// Prints the line that starts a run:
/// `training ALGO on TASK for N steps (seed S, lr L, DETAIL) → OUT`.
fn announce(cfg: &Config, task: &str, detail: &str, out: &Path) {
    println!(
        "training {} on {task} for {} steps (seed {}, lr {}, {detail}) → {}",
        cfg.algo.name(),
        cfg.total_steps,
        cfg.seed,
        cfg.lr,
        out.display()
    );
}

/// Trains with a progress bar and Ctrl-C handling, then writes the run report (when the run
/// finished and its config asks for an evaluation).
fn train_with_progress(trainer: Trainer, out: &Path) -> Result<(TrainSummary, Option<Report>)> {
    let total = trainer.cfg.total_steps;
    let detail = format!(
        "{} envs × {} horizon",
        trainer.cfg.num_envs, trainer.cfg.horizon
    );
    announce(&trainer.cfg, &trainer.task.name, &detail, out);
    let pb = crate::util::train_bar(total);
    catch_ctrl_c();
    let mut announced = false;
    let s = run_train(trainer, out, |m| {
        pb.set_position(m.steps);
        pb.set_message(format!(
            "{:.0} steps/s  success {:.2}  return {:.2}  ep len {:.0}",
            m.steps_per_sec, m.success_rate, m.ep_return, m.ep_len
        ));
        if m.steps >= total && !announced {
            announced = true;
            pb.set_message("evaluating and writing the report".to_string());
        }
        !STOP.load(std::sync::atomic::Ordering::SeqCst)
    })?;
    let report = if s.checkpoint.config.eval_episodes > 0 && !s.stopped {
        Some(write_report(out, &Saved::OnPolicy(s.checkpoint.clone()))?)
    } else {
        None
    };
    pb.finish_and_clear();
    Ok((s, report))
}

/// Prints the end of a finished (or stopped) run of either family.
fn print_summary<C>(s: &RunSummary<C>, report: Option<&Report>) {
    if s.stopped {
        println!(
            "interrupted at {} steps: resumable checkpoint {} (halffield train --resume {} --out {})",
            s.last.steps,
            s.out.join("latest.json").display(),
            s.out.join("latest.json").display(),
            s.out.display()
        );
        return;
    }
    let m = &s.last;
    println!(
        "done: {} steps in {:.1} s ({:.0} steps/s); last 100 training episodes: success {:.3}, return {:.3}",
        m.steps, m.secs, m.steps_per_sec, m.success_rate, m.ep_return
    );
    let Some(rep) = report else {
        println!(
            "files in {}: config.toml task.toml metrics.csv metrics.jsonl latest.json best.json",
            s.out.display()
        );
        return;
    };
    match rep.first_99 {
        Some((steps, secs)) => println!(
            "training success first reached 0.99 (100-episode window) at {steps} steps, {secs:.1} s"
        ),
        None => println!("the training success window never reached 0.99"),
    }
    for (r, how) in [(&rep.eval, "stochastic"), (&rep.greedy, "greedy")] {
        if let Some(r) = r {
            println!(
                "evaluation ({} episodes, {how}): success {:.4} wilson95 [{:.4}, {:.4}], avg steps to goal {:.1}",
                r.episodes, r.success_rate, r.wilson95[0], r.wilson95[1], r.avg_steps_to_goal
            );
        }
    }
    for n in &rep.notes {
        println!("note: {n}");
    }
    let names: Vec<&str> = rep.files.iter().map(|(f, _)| f.as_str()).collect();
    println!(
        "files in {}: {} report.md",
        s.out.display(),
        names.join(" ")
    );
    println!("report: {}", s.out.join("report.md").display());
}

/// `halffield` with no subcommand: HA-PPO on `empty-goal` with the default config, into a fresh
/// `runs/ha-ppo-empty-goal-seed0[-N]` directory (an existing run is never overwritten).
pub fn main_job() -> Result<()> {
    let cfg = Config::default();
    let task = TaskConfig::preset("empty-goal")
        .ok_or_else(|| anyhow::anyhow!("the empty-goal preset is missing"))?;
    let base = PathBuf::from("runs").join(format!(
        "{}-{}-seed{}",
        cfg.algo.name(),
        task.name,
        cfg.seed
    ));
    let out = fresh_dir(&base);
    println!(
        "halffield main job: train {} on {} ({} steps, default config), evaluate {} episodes, write the report. \
         `halffield --help` lists the subcommands.",
        cfg.algo.name(),
        task.name,
        cfg.total_steps,
        cfg.eval_episodes
    );
    if out != base {
        println!(
            "{} already exists: this run goes to {} (resume an interrupted run with `halffield train --resume DIR/latest.json --out DIR`)",
            base.display(),
            out.display()
        );
    }
    let trainer = Trainer::new(cfg, task)?;
    let s = train_with_progress(trainer, &out)?;
    print_summary(&s.0, s.1.as_ref());
    if s.0.stopped {
        // As `train`: Ctrl-C after the checkpoint exits with 130.
        use std::io::Write;
        std::io::stdout().flush().ok();
        std::process::exit(crate::train::EXIT_INTERRUPTED);
    }
    Ok(())
}

/// `base`, or `base-2`, `base-3`, … : the first that does not exist.
fn fresh_dir(base: &Path) -> PathBuf {
    if !base.exists() {
        return base.to_path_buf();
    }
    let name = base
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    (2u32..)
        .map(|i| base.with_file_name(format!("{name}-{i}")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| base.to_path_buf())
}

/// `halffield eval --checkpoint`: any learner's checkpoint on its task (or `task`).
pub fn eval(
    path: &Path,
    task: Option<TaskConfig>,
    episodes: u64,
    seed: u64,
    greedy: bool,
    json: bool,
) -> Result<()> {
    if episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let pb = if json {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(episodes)
    };
    let progress = |n| pb.set_position(n);
    let (r, about) = if AcCheckpoint::is_ac(path) {
        let ck = AcCheckpoint::load(path)?;
        let mut task = task.unwrap_or_else(|| ck.task.clone());
        // A preset given by name carries HFO's default features; play with the set trained on.
        task.features = ck.task.features;
        let r = evaluate_ac(&ck, &task, episodes, seed, greedy, progress)?;
        let how = if greedy { "greedy" } else { "exploring" };
        let about = format!(
            "{} {} steps trained, {how}",
            ck.config.algo.name(),
            ck.steps
        );
        (r, about)
    } else {
        let ck = Saved::load(path)?;
        let task = task.unwrap_or_else(|| ck.task().clone());
        let r = ck.evaluate_on(&task, episodes, seed, greedy, progress)?;
        (r, format!("{} steps trained", ck.steps()))
    };
    pb.finish_and_clear();
    if json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!("checkpoint {} ({about})", path.display());
        crate::util::print_eval(&r);
    }
    Ok(())
}

/// `halffield curves`: the learning curves of several runs in one figure (seed 000 Fig. 4 style).
/// Runs with the same label (algorithm, plus " printed" for PAPPO with eq. 5 as printed) form one
/// series: at each update its line is the mean over the runs (seeds) and its band spans the
/// lowest to the highest run, so the figure shows the spread across seeds (not a pooled binomial
/// interval). `metric` is `train` (each run's last-100-episode training success), `eval` or
/// `eval-greedy` (the periodic evaluations of `eval_every`, stochastic or greedy policy).
#[cfg(feature = "render")]
pub fn curves(runs: &[PathBuf], out: &Path, title: &str, metric: &str) -> Result<()> {
    use halffield::learn::PappoClip;
    use halffield::learn::train::{Metrics, read_metrics};
    use halffield::render::plot::{Series, learning_curve};
    if runs.is_empty() {
        bail!("give at least one run directory");
    }
    let pick: fn(&Metrics) -> Option<f64> = match metric {
        "train" => |m| (m.episodes > 0).then_some(m.success_rate),
        "eval" => |m| m.eval_success,
        "eval-greedy" => |m| m.eval_greedy_success,
        _ => bail!("unknown --metric `{metric}`: use train, eval or eval-greedy"),
    };
    let mut groups: Vec<(String, Vec<Curve>)> = Vec::new();
    for r in runs {
        let cfg_path = r.join("config.toml");
        if !cfg_path.exists() {
            bail!("{} is not a run directory (no config.toml)", r.display());
        }
        let text = crate::util::read_checked_text(&cfg_path)?;
        let cfg: Config = toml::from_str(&text)
            .map_err(|e| anyhow::anyhow!("invalid {}: {e}", cfg_path.display()))?;
        let mut label = cfg.algo.name().to_string();
        if cfg.algo == Algo::Pappo && cfg.pappo_clip == PappoClip::Eq5 {
            label.push_str(" printed");
        }
        let pts: Vec<(f64, f64)> = read_metrics(&r.join("metrics.jsonl"))?
            .iter()
            .filter_map(|m| pick(m).map(|y| (m.steps as f64, y)))
            .collect();
        if pts.is_empty() && metric != "train" {
            bail!(
                "{} has no `{metric}` points (periodic evaluation needs `eval_every` in the config)",
                r.display()
            );
        }
        match groups.iter_mut().find(|g| g.0 == label) {
            Some(g) => g.1.push(pts),
            None => groups.push((label, vec![pts])),
        }
    }
    let series: Vec<Series> = groups
        .iter()
        .map(|(label, runs)| Series {
            label: format!("{label} ({} seeds)", runs.len()),
            points: seed_band(runs),
        })
        .collect();
    learning_curve(&series, title, 900, 540).save_png(out)?;
    println!(
        "{} runs in {} curves ({metric}; line: mean over seeds, band: lowest to highest seed) → {}",
        runs.len(),
        series.len(),
        out.display()
    );
    Ok(())
}

/// One run's curve: (env steps, success rate) per logged update.
#[cfg(feature = "render")]
type Curve = Vec<(f64, f64)>;

/// Mean over runs and the lowest-to-highest band, point by point over the points all runs have
/// (runs of one configuration log at the same steps; the x of the first run is used).
#[cfg(feature = "render")]
fn seed_band(runs: &[Curve]) -> Vec<halffield::render::plot::CurvePoint> {
    let len = runs.iter().map(|r| r.len()).min().unwrap_or(0);
    (0..len)
        .map(|i| {
            let ys: Vec<f64> = runs.iter().map(|r| r[i].1).collect();
            halffield::render::plot::CurvePoint {
                x: runs[0][i].0,
                y: ys.iter().sum::<f64>() / ys.len() as f64,
                lo: ys.iter().copied().fold(f64::INFINITY, f64::min),
                hi: ys.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{config, fresh_dir};
    use crate::train::TrainArgs;
    use halffield::learn::Algo;

    #[cfg(feature = "render")]
    #[test]
    fn curves_band_spans_the_seeds_and_the_line_is_their_mean() {
        let runs = vec![
            vec![(100.0, 0.2), (200.0, 0.6), (300.0, 0.9)],
            vec![(100.0, 0.4), (200.0, 0.2)],
            vec![(100.0, 0.0), (200.0, 0.4), (300.0, 1.0)],
        ];
        let b = super::seed_band(&runs);
        assert_eq!(b.len(), 2, "only the points every seed has");
        assert!((b[0].y - 0.2).abs() < 1e-12 && b[0].lo == 0.0 && b[0].hi == 0.4);
        assert!((b[1].y - 0.4).abs() < 1e-12 && b[1].lo == 0.2 && b[1].hi == 0.6);
        assert_eq!(b[1].x, 200.0);
    }

    fn args(algo: Option<&str>, file: &std::path::Path) -> TrainArgs {
        TrainArgs {
            algo: algo.map(str::to_string),
            action_space: None,
            obs: None,
            task: "empty-goal".into(),
            threads: None,
            steps: None,
            seed: None,
            preset: "fast".into(),
            config: Some(file.to_path_buf()),
            resume: None,
            out: "unused".into(),
        }
    }

    #[test]
    fn explicit_algo_is_not_overridden_by_the_config_files_algo_key() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("c.toml");
        std::fs::write(&file, "algo = \"ppo\"\nthreads = 2\n").unwrap();
        // Every explicit --algo wins, ha-ppo (the flag's old default value) included.
        for (flag, want) in [
            ("ha-ppo", Algo::HaPpo),
            ("pappo", Algo::Pappo),
            ("h-ppo", Algo::HPpo),
        ] {
            let cfg = config(&args(Some(flag), &file)).unwrap();
            assert_eq!(cfg.algo, want, "--algo {flag}");
            assert_eq!(cfg.threads, 2);
        }
        // Without --algo the file's key is used.
        assert_eq!(config(&args(None, &file)).unwrap().algo, Algo::Ppo);
        // --threads wins over the file too; 0 is a clear error.
        let mut a = args(None, &file);
        a.threads = Some(1);
        assert_eq!(config(&a).unwrap().threads, 1);
        a.threads = Some(0);
        let e = config(&a).unwrap_err().to_string();
        assert!(e.contains("threads"), "{e}");
    }

    #[test]
    fn the_main_job_never_reuses_an_existing_run_directory() {
        let tmp = tempfile::tempdir().unwrap();
        let base = tmp.path().join("ha-ppo-empty-goal-seed0");
        assert_eq!(fresh_dir(&base), base);
        std::fs::create_dir(&base).unwrap();
        let second = tmp.path().join("ha-ppo-empty-goal-seed0-2");
        assert_eq!(fresh_dir(&base), second);
        std::fs::create_dir(&second).unwrap();
        assert_eq!(
            fresh_dir(&base),
            tmp.path().join("ha-ppo-empty-goal-seed0-3")
        );
    }
}
