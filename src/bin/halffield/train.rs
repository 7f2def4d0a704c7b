//! `halffield train` and `halffield curves`: the arguments, and the dispatch to [`crate::learning`]
//! (the `learn` feature) or a clear error without it.

use std::path::PathBuf;

use anyhow::Result;

/// The arguments of `halffield train`.
#[derive(clap::Args)]
pub struct TrainArgs {
    /// Algorithm: ppo, h-ppo, pappo, ha-ppo.
    #[arg(long, default_value = "ha-ppo")]
    pub algo: String,
    /// Task preset or TOML file.
    #[arg(long, default_value = "empty-goal")]
    pub task: String,
    /// Total env steps (overrides the config).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Root seed (overrides the config).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Hyper-parameter preset: `fast` (default, minutes-scale) or `paper` (seed 000 Table V).
    #[arg(long, default_value = "fast")]
    pub preset: String,
    /// A TOML file of hyper-parameters over the preset (keys as in the run's config.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Resume from a checkpoint (its config and task; `--steps` may raise the budget).
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// The arguments of `halffield curves`.
#[derive(clap::Args)]
pub struct CurvesArgs {
    /// Run directories (each with config.toml and metrics.jsonl).
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
    /// Title.
    #[arg(long, default_value = "SUCCESS RATE DURING TRAINING")]
    pub title: String,
}

/// Runs `halffield train`.
#[cfg(feature = "learn")]
pub fn run(a: TrainArgs) -> Result<()> {
    crate::learning::train(a)
}

/// Without the `learn` feature: a clear error.
#[cfg(not(feature = "learn"))]
pub fn run(_a: TrainArgs) -> Result<()> {
    anyhow::bail!(
        "`train` needs the learning module: build with `--features learn` (cargo run --release --features learn -- train …)"
    )
}

/// Runs `halffield curves`.
#[cfg(all(feature = "learn", feature = "render"))]
pub fn curves(a: CurvesArgs) -> Result<()> {
    crate::learning::curves(&a.runs, &a.out, &a.title)
}

/// Without the `learn` and `render` features: a clear error.
#[cfg(not(all(feature = "learn", feature = "render")))]
pub fn curves(_a: CurvesArgs) -> Result<()> {
    anyhow::bail!("`curves` needs the `learn` and `render` features (both on by default)")
}
