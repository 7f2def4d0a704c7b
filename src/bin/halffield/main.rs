//! The `halffield` command line: evaluate, benchmark, list tasks, replay HFO traces.
//!
//! With no arguments it runs the main job on built-in defaults: train HA-PPO on `empty-goal`
//! (the `learn` feature, on by default), evaluate it for 1,000 episodes and write the run report
//! (learning curve, heatmap, video, `report.md`) into a fresh `runs/ha-ppo-empty-goal-seed0*`
//! directory. Without `learn` it evaluates the `chase` baseline instead.

use std::io::Write;

use anyhow::Result;
use clap::{Parser, Subcommand};

#[cfg(feature = "learn")]
mod ac;
mod bench;
mod eval;
mod export;
mod fuzz;
#[cfg(feature = "learn")]
mod learning;
mod media;
mod record;
#[cfg(feature = "learn")]
mod report;
mod tasks;
mod trace;
mod train;
mod util;
mod view;

#[derive(Parser)]
#[command(
    name = "halffield",
    version,
    about = "RoboCup 2D Half Field Offense, in process: train, evaluate, benchmark, replay HFO traces, record, render, heatmaps, .rcg export",
    long_about = "RoboCup 2D Half Field Offense, in process: train, evaluate, benchmark, replay HFO traces, record, render, heatmaps, .rcg export.\n\nWith no subcommand: the main job, which trains HA-PPO on `empty-goal` with the default config, evaluates it (1,000 episodes) and writes a report (learning curve, heatmap, video, report.md) into a fresh runs/ha-ppo-empty-goal-seed0 directory."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Cmd>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Evaluate a policy: success rate (Wilson 95 %), steps to goal, status counts.
    Eval(eval::EvalArgs),
    /// Train a learner (ppo, h-ppo, pappo, ha-ppo) on a task; needs the `learn` feature.
    Train(train::TrainArgs),
    /// Learning curves of several `train` runs in one PNG (one curve per algorithm: mean over seeds,
    /// band from the lowest to the highest seed); needs the `learn` and `render` features.
    Curves(train::CurvesArgs),
    /// List the task presets and their settings.
    Tasks(tasks::TasksArgs),
    /// Replay HFO API calls (one per line, e.g. `Dash(100,142.881)`) from recorded episode starts and
    /// write a per-cycle CSV with the oracle traces' columns, hidden steps included.
    Trace(trace::TraceArgs),
    /// Env-only throughput (features included) with a policy, over K envs on J threads.
    Bench(bench::BenchArgs),
    /// Record episodes of a policy to a versioned JSON-lines file (replayable, reproducible).
    Record(record::RecordArgs),
    /// Render episodes (a recording, or live from task + policy + seed) to a PNG sequence
    /// (`--out DIR`), an animated GIF (`.gif`) or an H.264 MP4 (`.mp4`).
    Render(media::RenderArgs),
    /// Position-distribution heatmap (PNG + CSV of the bins beside it).
    Heatmap(media::HeatmapArgs),
    /// Watch a live match (`--task`, `--policy`) or a recording (`--recording`) in a window;
    /// needs the `viewer` feature. Press H in the window for the keyboard shortcuts.
    View(view::ViewArgs),
    /// Export a recording as rcssserver's text game log (v5), for rcssmonitor / soccerwindow2.
    Export(export::ExportArgs),
    /// Fuzz and soak: random tasks, actions (NaN, ±inf, huge, out of range) and reset/step
    /// interleavings on Env and VecEnv, every invariant checked after every step.
    Fuzz(fuzz::FuzzArgs),
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let r = match cli.command {
        #[cfg(feature = "learn")]
        None => learning::main_job(),
        #[cfg(not(feature = "learn"))]
        None => {
            println!(
                "halffield: built without the `learn` feature, so the main job (training HA-PPO on \
                 `empty-goal`) is not available; evaluating the `chase` baseline on `empty-goal` \
                 (1,000 episodes) instead. See `halffield --help`."
            );
            eval::cmd_eval("empty-goal", "chase", 1000, 0, None, false)
        }
        Some(Cmd::Eval(a)) => eval::run(a),
        Some(Cmd::Train(a)) => train::run(a),
        Some(Cmd::Curves(a)) => train::curves(a),
        Some(Cmd::Tasks(a)) => tasks::run(a),
        Some(Cmd::Trace(a)) => trace::run(a),
        Some(Cmd::Bench(a)) => bench::run(a),
        Some(Cmd::Record(a)) => record::run(a),
        Some(Cmd::Render(a)) => media::cmd_render(a),
        Some(Cmd::Heatmap(a)) => media::cmd_heatmap(a),
        Some(Cmd::View(a)) => view::run(a),
        Some(Cmd::Export(a)) => export::run(a),
        Some(Cmd::Fuzz(a)) => fuzz::run(a),
    };
    std::io::stdout().flush().ok();
    r
}
