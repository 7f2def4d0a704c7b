//! The run report `halffield train` writes from the final checkpoint: final evaluation, learning curve, heatmap and
//! video of the final policy, and `report.md`, an index of every file of the run directory.
//!
//! # How it works
//! 1. `eval.json`: [`evaluate_agent`] on the checkpoint's task, `eval_episodes` episodes, stochastic
//!    policy (the papers' protocol); `eval-greedy.json` too when `eval_greedy` is set.
//! 2. `learning_curve.png` (feature `render`): one point per update from `metrics.jsonl`, the
//!    success rate of the last min(episodes, 100) training episodes with its Wilson 95 % band
//!    (`halffield::render::plot`, drawn on the CPU).
//! 3. `heatmap.png` / `heatmap.csv` (agent positions over `report_heatmap_episodes` episodes) and
//!    `policy.mp4` (feature `video`; else the PNG frames in `policy_frames/`) of
//!    `report_video_episodes` episodes, through the GPU renderer. Without a GPU adapter (or the
//!    `render` feature) they are skipped with a note: the report never fails the training.
//! 4. `report.md`: the results and a table of the files.

use std::fmt::Write as _;
use std::path::Path;

use halffield::agents::EvalReport;
use halffield::learn::offpolicy::Saved;
use halffield::learn::train::{LearnError, Metrics, Result, read_metrics};

/// What the report holds.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// The stochastic evaluation (`eval.json`).
    pub eval: Option<EvalReport>,
    /// The greedy evaluation (`eval-greedy.json`).
    pub greedy: Option<EvalReport>,
    /// Files written, with what they hold (relative to the run directory).
    pub files: Vec<(String, String)>,
    /// Skipped parts and why.
    pub notes: Vec<String>,
    /// First update whose training window (≥ 50 episodes) reached 0.99 success: (steps, seconds).
    pub first_99: Option<(u64, f64)>,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> LearnError + '_ {
    move |err| LearnError::Io {
        path: path.display().to_string(),
        err,
    }
}

/// The first update whose training window (at least 50 episodes) had success ≥ `rate`.
pub fn first_reaching(metrics: &[Metrics], rate: f64) -> Option<(u64, f64)> {
    metrics
        .iter()
        .find(|m| m.episodes >= 50 && m.success_rate >= rate)
        .map(|m| (m.steps, m.secs))
}

/// The learning curve of a run: success of the last min(episodes, 100) training episodes per
/// update, with its Wilson 95 % band.
#[cfg(feature = "render")]
pub fn curve(metrics: &[Metrics]) -> Vec<halffield::render::plot::CurvePoint> {
    metrics
        .iter()
        .filter(|m| m.episodes > 0)
        .map(|m| {
            let n = m.episodes.min(100);
            let k = (m.success_rate * n as f64).round() as u64;
            halffield::render::plot::CurvePoint::wilson(m.steps as f64, k, n)
        })
        .collect()
}

fn save_json(path: &Path, r: &EvalReport) -> Result<()> {
    let text = serde_json::to_string_pretty(r).map_err(|e| LearnError::Config(e.to_string()))?;
    std::fs::write(path, text).map_err(io_err(path))
}

/// Writes the report of the run in `out` for its final checkpoint `ck` (see the module doc).
pub fn write_report(out: &Path, ck: &Saved) -> Result<Report> {
    let cfg = ck.config();
    let mut rep = Report::default();
    for (f, what) in [
        (
            "config.toml",
            "training configuration (`--config` takes this format)",
        ),
        ("task.toml", "the task (`--task` takes this file)"),
        (
            "metrics.csv",
            "one row per update: training success / return / length over the last 100 episodes, losses, entropy, KL, timings",
        ),
        ("metrics.jsonl", "the same rows as JSON lines"),
        (
            "latest.json",
            "final checkpoint (`halffield eval --checkpoint`, `train --resume`)",
        ),
        ("best.json", "checkpoint of the best training window"),
        (
            "saliency.csv",
            "off-policy learners: mean |∂ max_a Q / ∂ input| per observation feature over the last replayed states",
        ),
    ] {
        if out.join(f).exists() {
            rep.files.push((f.into(), what.into()));
        }
    }
    let eval_seed = cfg.seed.wrapping_add(1_000_003);
    if cfg.eval_episodes > 0 {
        let r = ck.evaluate_on(ck.task(), cfg.eval_episodes, eval_seed, false, |_| {})?;
        save_json(&out.join("eval.json"), &r)?;
        rep.files.push((
            "eval.json".into(),
            format!(
                "final evaluation, {} episodes, stochastic policy",
                r.episodes
            ),
        ));
        rep.eval = Some(r);
        if cfg.eval_greedy {
            let r = ck.evaluate_on(ck.task(), cfg.eval_episodes, eval_seed, true, |_| {})?;
            save_json(&out.join("eval-greedy.json"), &r)?;
            rep.files.push((
                "eval-greedy.json".into(),
                format!("final evaluation, {} episodes, greedy policy", r.episodes),
            ));
            rep.greedy = Some(r);
        }
    }
    let metrics_path = out.join("metrics.jsonl");
    let metrics = if metrics_path.exists() {
        read_metrics(&metrics_path)?
    } else {
        Vec::new()
    };
    rep.first_99 = first_reaching(&metrics, 0.99);
    media(out, ck, &metrics, &mut rep);
    let md = markdown(ck, &metrics, &rep);
    let p = out.join("report.md");
    std::fs::write(&p, md).map_err(io_err(&p))?;
    Ok(rep)
}

#[cfg(not(feature = "render"))]
fn media(_out: &Path, _ck: &Saved, _metrics: &[Metrics], rep: &mut Report) {
    rep.notes.push(
        "learning curve, heatmap and video skipped: this build has no `render` feature".into(),
    );
}

#[cfg(feature = "render")]
fn media(out: &Path, ck: &Saved, metrics: &[Metrics], rep: &mut Report) {
    use halffield::render::plot::{Series, learning_curve};
    let pts = curve(metrics);
    if pts.is_empty() {
        rep.notes
            .push("learning curve skipped: no finished training episodes".into());
    } else {
        let title = format!(
            "{} ON {}, SEED {}",
            ck.config().algo.name(),
            ck.task().name,
            ck.config().seed
        );
        let f = learning_curve(
            &[Series {
                label: ck.config().algo.name().into(),
                points: pts,
            }],
            &title,
            800,
            480,
        );
        match f.save_png(out.join("learning_curve.png")) {
            Ok(()) => rep.files.push((
                "learning_curve.png".into(),
                "training success rate (last 100 episodes) vs env steps, Wilson 95 % band".into(),
            )),
            Err(e) => rep.notes.push(format!("learning curve not written: {e}")),
        }
    }
    if let Err(e) = gpu_media(out, ck, rep) {
        rep.notes
            .push(format!("heatmap / video of the final policy skipped: {e}"));
    }
}

/// Heatmap and video: the parts that need a GPU adapter (lavapipe will do).
#[cfg(feature = "render")]
fn gpu_media(
    out: &Path,
    ck: &Saved,
    rep: &mut Report,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    use halffield::render::heatmap::{Entity, Heatmap};
    use halffield::render::{Renderer, Style, VideoConfig, open_sink, scene_with_trails};
    let (heat_eps, video_eps) = (
        ck.config().report_heatmap_episodes,
        ck.config().report_video_episodes,
    );
    if heat_eps == 0 && video_eps == 0 {
        return Ok(());
    }
    let mut renderer = Renderer::new()?;
    let seed = ck.config().seed.wrapping_add(2_000_003);
    if heat_eps > 0 {
        let mut h = Heatmap::new(1.0);
        let mut agent = None;
        run_policy(ck, heat_eps, seed, true, |v| {
            let id = *agent.get_or_insert_with(|| v.env.agent_ids()[0]);
            for c in &v.cycles {
                h.add(&c.state_before, Entity::Player(id));
            }
        })?;
        let title = format!(
            "{} {}: AGENT POSITIONS, {heat_eps} EPISODES",
            ck.task().name,
            ck.config().algo.name()
        );
        let frame = renderer.render(&h.to_scene(&title, 800, 640))?;
        frame.save_png(out.join("heatmap.png"))?;
        h.write_csv(&out.join("heatmap.csv"))?;
        rep.files.push((
            "heatmap.png".into(),
            format!("agent-position heatmap of the final policy, {heat_eps} episodes"),
        ));
        rep.files
            .push(("heatmap.csv".into(), "the heatmap's bins".into()));
    }
    if video_eps > 0 {
        let style = Style {
            trail_len: 10,
            ..Style::sized(640, 416)
        };
        let name = if cfg!(feature = "video") {
            "policy.mp4"
        } else {
            "policy_frames"
        };
        let mut sink = open_sink(&out.join(name), VideoConfig::default())?;
        let mut history = Vec::new();
        let mut episode = 0u64;
        let mut err = None;
        run_policy(ck, video_eps, seed, true, |v| {
            let done = v.done();
            for c in v.cycles {
                history.push(c.state_before);
                let from = history.len().saturating_sub(style.trail_len + 1);
                if let Some(sc) = scene_with_trails(&history[from..], &style) {
                    let sc = sc.with_caption(
                        &style,
                        1,
                        &format!("{} EPISODE {episode}", ck.config().algo.name()),
                    );
                    if err.is_none() {
                        err = renderer.render(&sc).and_then(|f| sink.push(&f)).err();
                    }
                }
            }
            if done {
                episode += 1;
                history.clear();
            }
        })?;
        if let Some(e) = err {
            return Err(e.into());
        }
        let frames = sink.frames();
        sink.finish()?;
        rep.files.push((
            name.into(),
            format!(
                "{video_eps} episodes of the final policy (stochastic), {frames} frames at 10 fps{}",
                if cfg!(feature = "video") {
                    ""
                } else {
                    " as PNGs (MP4 needs the `video` feature)"
                }
            ),
        ));
    }
    Ok(())
}

/// Runs `episodes` episodes of the checkpoint's stochastic policy on its task through the
/// [`halffield::agents::rollout`] loop, calling `f` after every step (with the step's cycle log when
/// `record`).
pub fn run_policy(
    ck: &Saved,
    episodes: u64,
    seed: u64,
    record: bool,
    f: impl FnMut(halffield::agents::StepView<'_>),
) -> Result<()> {
    let mut env = halffield::hfo::Env::new(ck.task().clone())?;
    let mut pol = ck.policy(false);
    halffield::agents::rollout(
        &mut env,
        pol.as_mut(),
        halffield::agents::Controls::FirstAgent,
        episodes,
        seed,
        record,
        f,
    )?;
    Ok(())
}

fn eval_line(r: &EvalReport) -> String {
    format!(
        "success {:.4} (Wilson 95 % [{:.4}, {:.4}]) over {} episodes, {:.1} steps to goal, statuses {}",
        r.success_rate,
        r.wilson95[0],
        r.wilson95[1],
        r.episodes,
        r.avg_steps_to_goal,
        r.status_counts
            .iter()
            .filter(|(_, v)| **v > 0)
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

fn markdown(ck: &Saved, metrics: &[Metrics], rep: &Report) -> String {
    let mut s = String::new();
    let cfg = ck.config();
    let _ = writeln!(
        s,
        "# {} on {}, seed {}\n",
        cfg.algo.name(),
        ck.task().name,
        cfg.seed
    );
    if let Some(m) = metrics.last() {
        let _ = writeln!(
            s,
            "Trained {} env steps in {:.1} s ({:.0} steps/s end to end); last 100 training episodes: success {:.3}, return {:.3}.\n",
            m.steps, m.secs, m.steps_per_sec, m.success_rate, m.ep_return
        );
    }
    match rep.first_99 {
        Some((steps, secs)) => {
            let _ = writeln!(
                s,
                "First training window at ≥ 0.99 success: {steps} steps, {secs:.1} s.\n"
            );
        }
        None => {
            let _ = writeln!(s, "The training window never reached 0.99 success.\n");
        }
    }
    if let Some(r) = &rep.eval {
        let _ = writeln!(s, "Evaluation (stochastic): {}.\n", eval_line(r));
    }
    if let Some(r) = &rep.greedy {
        let _ = writeln!(s, "Evaluation (greedy): {}.\n", eval_line(r));
    }
    let _ = writeln!(s, "| file | what |\n|---|---|");
    for (f, what) in &rep.files {
        let _ = writeln!(s, "| `{f}` | {what} |");
    }
    let _ = writeln!(s, "| `report.md` | this index |");
    if !rep.notes.is_empty() {
        let _ = writeln!(s, "\nNotes:\n");
        for n in &rep.notes {
            let _ = writeln!(s, "- {n}");
        }
    }
    s
}
