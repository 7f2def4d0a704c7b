//! `halffield view`: the winit + egui window (the `viewer` feature), live or replaying a recording.

use std::path::PathBuf;

use anyhow::Result;

#[cfg(feature = "viewer")]
use crate::util::load_task;

/// The arguments of `halffield view`.
#[derive(clap::Args)]
#[cfg_attr(
    not(feature = "viewer"),
    expect(
        dead_code,
        reason = "without `viewer` the command only reports the missing feature"
    )
)]
pub struct ViewArgs {
    /// Recording to replay (else a live match of `--task` and `--policy`).
    #[arg(long)]
    pub recording: Option<PathBuf>,
    /// Task preset or TOML file (live).
    #[arg(long, default_value = "against-keeper")]
    pub task: String,
    /// Policy of the offense agents (live): chase, chase-corner, handcoded, shoot-move, dribble-shoot, dribbleto-kickto, random, noop, or checkpoint:PATH (a `train` checkpoint, `learn` feature).
    #[arg(long, default_value = "handcoded")]
    pub policy: String,
    /// Policy of the defense agents, if the task has any (live).
    #[arg(long, default_value = "chase")]
    pub defense_policy: String,
    /// Root seed (live); R in the window starts the next one.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Initial speed: 0.25, 0.5, 1 (real time, 10 cycles/s), 2, 4, 8, 16, 32 or max.
    #[arg(long, default_value = "1")]
    pub speed: String,
    /// Window size WIDTHxHEIGHT (logical pixels).
    #[arg(long, default_value = "1280x800")]
    pub size: String,
    /// Save the last frame drawn as PNG (with --exit-after-frames).
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Close the window after this many frames.
    #[arg(long)]
    pub exit_after_frames: Option<u64>,
    /// Print frame-time statistics when the window closes.
    #[arg(long)]
    pub stats: bool,
    /// Do not wait for the display refresh (measures the frame time at full speed).
    #[arg(long)]
    pub no_vsync: bool,
}

/// Runs `halffield view`.
#[cfg(feature = "viewer")]
pub fn run(a: ViewArgs) -> Result<()> {
    use halffield::viewer::{self, Source, ViewerOptions, controller::parse_speed};
    let size = a
        .size
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
        .filter(|&(w, h)| (1..=16384).contains(&w) && (1..=16384).contains(&h))
        .ok_or_else(|| {
            anyhow::anyhow!("--size takes WIDTHxHEIGHT, e.g. 1280x800, not `{}`", a.size)
        })?;
    let speed = parse_speed(&a.speed).ok_or_else(|| {
        anyhow::anyhow!(
            "--speed takes 0.25, 0.5, 1, 2, 4, 8, 16, 32 or max, not `{}`",
            a.speed
        )
    })?;
    let source = match a.recording {
        Some(path) => Source::Replay(path),
        None => Source::Live {
            task: Box::new(load_task(&a.task)?),
            offense: a.policy,
            defense: a.defense_policy,
            seed: a.seed,
        },
    };
    viewer::run(ViewerOptions {
        source,
        size,
        speed,
        screenshot: a.screenshot,
        exit_after_frames: a.exit_after_frames,
        stats: a.stats,
        vsync: !a.no_vsync,
    })?;
    Ok(())
}

/// Without the `viewer` feature: a clear error.
#[cfg(not(feature = "viewer"))]
pub fn run(_a: ViewArgs) -> Result<()> {
    anyhow::bail!(
        "built without the viewer feature: cargo run --release --features viewer -- view …"
    )
}
