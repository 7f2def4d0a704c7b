//! `halffield train --algo ddpg | td3 | sac | pa-ddpg` and `eval --checkpoint` of their
//! checkpoints: the actor–critic learners of `halffield::learn::ac`, with the run report of the
//! PPO family (evaluation, learning curve, agent and ball heatmaps of the test episodes,
//! `report.md`).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Result, bail};

use halffield::agents::EvalReport;
use halffield::hfo::{FeatureSet, TaskConfig};
use halffield::learn::ac::trainer::{AcSummary, evaluate_ac, train as ac_train};
use halffield::learn::ac::{AcAlgo, AcCheckpoint, AcConfig};

use crate::train::TrainArgs;

/// The run's config: the thesis' Table 3.1 for the algorithm, then the `--config` file's keys,
/// then `--action-space`, `--steps`, `--seed`.
pub fn config(a: &TrainArgs, algo: AcAlgo) -> Result<AcConfig> {
    if a.preset != "fast" && a.preset != "thesis" {
        bail!(
            "--preset {} is a PPO-family preset; the actor–critic learners have `thesis` (Table 3.1, the default)",
            a.preset
        );
    }
    let mut cfg = AcConfig::thesis(algo);
    if let Some(p) = &a.config {
        cfg = crate::util::overlay_config(&cfg, p)?;
        cfg.algo = algo;
    }
    if let Some(s) = &a.action_space {
        cfg.action_space = s.clone();
    }
    a.override_budget(&mut cfg.total_steps, &mut cfg.seed);
    cfg.validate()
        .map_err(|e| anyhow::anyhow!("invalid config: {e}"))?;
    Ok(cfg)
}

/// Trains, evaluates and writes the report.
pub fn train(a: &TrainArgs, algo: AcAlgo, task: TaskConfig) -> Result<()> {
    if a.resume.is_some() {
        bail!(
            "--resume is not supported for {} (the replay buffer is not checkpointed): start a new run",
            algo.name()
        );
    }
    let cfg = config(a, algo)?;
    if cfg.algo == AcAlgo::PaDdpg && a.action_space.as_deref().is_some_and(|s| s != "low") {
        bail!("pa-ddpg uses HFO's low-level DASH/TURN/KICK (--action-space low)");
    }
    println!(
        "training {} ({} actions, {} observations) on {} for {} steps (seed {}, lr actor {} / critic {}) → {}",
        cfg.algo.name(),
        if cfg.algo == AcAlgo::PaDdpg {
            "hfo low-level"
        } else {
            &cfg.action_space
        },
        features_name(task.features),
        task.name,
        cfg.total_steps,
        cfg.seed,
        cfg.lr_actor,
        cfg.lr_critic,
        a.out.display()
    );
    let pb = crate::util::train_bar(cfg.total_steps);
    let s = ac_train(cfg.clone(), task, &a.out, |m| {
        pb.set_position(m.steps);
        pb.set_message(format!(
            "{:.0} steps/s  success {:.2}  return {:.1}  ep len {:.0}",
            m.steps_per_sec, m.success_rate, m.ep_return, m.ep_len
        ));
        true
    })?;
    pb.finish_and_clear();
    let m = &s.last;
    println!(
        "done: {} steps, {} updates in {:.1} s ({:.0} steps/s); last 100 training episodes: success {:.3}, return {:.2}",
        m.steps, m.update, m.secs, m.steps_per_sec, m.success_rate, m.ep_return
    );
    if cfg.eval_episodes > 0 {
        report(&s)?;
    }
    Ok(())
}

fn features_name(f: FeatureSet) -> &'static str {
    match f {
        FeatureSet::Low => "low",
        FeatureSet::High => "high",
        FeatureSet::Gtb => "gtb",
        FeatureSet::Btg => "btg",
        FeatureSet::Bgopp => "bgopp",
    }
}

/// `eval.json` (greedy, `eval_episodes`), the heatmaps and `report.md`.
fn report(s: &AcSummary) -> Result<()> {
    let ck = &s.checkpoint;
    let out = &s.out;
    let n = ck.config.eval_episodes;
    let seed = ck.config.seed.wrapping_add(1_000_003);
    let r = evaluate_ac(ck, &ck.task, n, seed, true, |_| {})?;
    std::fs::write(out.join("eval.json"), serde_json::to_string_pretty(&r)?)?;
    crate::util::print_eval(&r);
    let mut notes = Vec::new();
    heatmaps(out, ck, n, seed, &mut notes);
    let mut md = String::new();
    let c = &ck.config;
    writeln!(
        md,
        "# {} on {} ({} observations)\n",
        c.algo.name(),
        ck.task.name,
        features_name(ck.task.features)
    )?;
    writeln!(
        md,
        "{} env steps, seed {}, actions `{}`, lr actor {} / critic {}, γ {}, batch {}, warm-up {}.\n",
        ck.steps,
        c.seed,
        if c.algo == AcAlgo::PaDdpg {
            "hfo low-level"
        } else {
            &c.action_space
        },
        c.lr_actor,
        c.lr_critic,
        c.gamma,
        c.batch,
        c.warmup
    )?;
    write_eval(&mut md, &r)?;
    writeln!(md, "\n| file | what |\n|---|---|")?;
    for (f, what) in [
        (
            "config.toml",
            "training configuration (`--config` takes it)",
        ),
        ("task.toml", "the task"),
        ("metrics.csv", "one row per `log_every` steps"),
        ("metrics.jsonl", "the same rows as JSON lines"),
        (
            "latest.json",
            "final checkpoint (`halffield eval --checkpoint`)",
        ),
        ("best.json", "checkpoint of the best training window"),
        ("eval.json", "final evaluation, greedy policy"),
        (
            "heatmap_agent.png",
            "agent positions over the test episodes",
        ),
        ("heatmap_agent.csv", "its bins"),
        ("heatmap_ball.png", "ball positions over the test episodes"),
        ("heatmap_ball.csv", "its bins"),
    ] {
        if out.join(f).exists() {
            writeln!(md, "| `{f}` | {what} |")?;
        }
    }
    for n in &notes {
        writeln!(md, "\nNote: {n}")?;
        println!("note: {n}");
    }
    std::fs::write(out.join("report.md"), md)?;
    println!("report: {}", out.join("report.md").display());
    Ok(())
}

fn write_eval(md: &mut String, r: &EvalReport) -> std::fmt::Result {
    writeln!(
        md,
        "Evaluation ({} episodes, greedy): success **{:.3}** (Wilson 95 % [{:.3}, {:.3}]), {:.1} steps to goal; statuses {:?}.",
        r.episodes,
        r.success_rate,
        r.wilson95[0],
        r.wilson95[1],
        r.avg_steps_to_goal,
        r.status_counts
    )
}

#[cfg(not(feature = "render"))]
fn heatmaps(_out: &Path, _ck: &AcCheckpoint, _n: u64, _seed: u64, notes: &mut Vec<String>) {
    notes.push("heatmaps skipped: this build has no `render` feature".into());
}

/// Agent and ball positions, every step of `n` greedy test episodes (the thesis' figures).
#[cfg(feature = "render")]
fn heatmaps(out: &Path, ck: &AcCheckpoint, n: u64, seed: u64, notes: &mut Vec<String>) {
    if let Err(e) = try_heatmaps(out, ck, n, seed) {
        notes.push(format!("heatmaps skipped: {e}"));
    }
}

#[cfg(feature = "render")]
fn try_heatmaps(out: &Path, ck: &AcCheckpoint, n: u64, seed: u64) -> Result<()> {
    use halffield::agents::{Policy, PolicyInput};
    use halffield::hfo::Env;
    use halffield::render::heatmap::{Entity, Heatmap};
    use halffield::render::with_renderer;
    let mut env = Env::new(ck.task.clone())?;
    let id = env.agent_ids()[0];
    let mut p = halffield::learn::ac::AcPolicy {
        agent: ck.agent.clone(),
        greedy: true,
        noise: 0.0,
    };
    let (mut ha, mut hb) = (Heatmap::new(1.0), Heatmap::new(1.0));
    let mut rng = halffield::seed::Rng::from_key(seed);
    let mut obs = env.reset(Some(seed))?.0.to_vec();
    let mut done = 0;
    while done < n {
        if let Some(st) = env.state() {
            ha.add(st, Entity::Player(id));
            hb.add(st, Entity::Ball);
        }
        let action = {
            let input = PolicyInput::for_agent(&env, 0, &obs)?;
            p.act(&input, &mut rng)
        };
        let st = env.step(&[action])?;
        let end = st.terminated || st.truncated;
        obs = st.obs.to_vec();
        if end {
            done += 1;
            if ck.task.step_mode == halffield::hfo::StepMode::Clean {
                obs = env.reset(None)?.0.to_vec();
            }
        }
    }
    for (h, what) in [(&ha, "agent"), (&hb, "ball")] {
        let title = format!(
            "{} {} ON {}: {} POSITIONS, {n} EPISODES",
            ck.config.algo.name(),
            ck.config.action_space,
            ck.task.name,
            what
        );
        let png = out.join(format!("heatmap_{what}.png"));
        h.write_csv(&png.with_extension("csv"))?;
        let sc = h.to_scene(&title, 800, 640);
        let frame = with_renderer(|r| r.render(&sc))?;
        frame.save_png(&png)?;
    }
    Ok(())
}
