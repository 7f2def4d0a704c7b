//! `halffield record`: episodes of a policy to a versioned JSON-lines recording.

use std::path::PathBuf;

use anyhow::{Result, bail};

use crate::util::{bar, load_task};

/// The arguments of `halffield record`.
#[derive(clap::Args)]
pub struct RecordArgs {
    /// Task preset or TOML file.
    #[arg(long, default_value = "empty-goal")]
    pub task: String,
    /// Built-in policy.
    #[arg(long, default_value = "chase")]
    pub policy: String,
    /// Episodes.
    #[arg(long, default_value_t = 10)]
    pub episodes: u64,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output file (JSON lines).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `halffield record`.
pub fn run(a: RecordArgs) -> Result<()> {
    cmd_record(&a.task, &a.policy, a.episodes, a.seed, &a.out)
}

fn cmd_record(
    task: &str,
    policy: &str,
    episodes: u64,
    seed: u64,
    out: &std::path::Path,
) -> Result<()> {
    if episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let t = load_task(task)?;
    let pb = bar(episodes, "episodes");
    let rec =
        halffield::logs::recording::record(t, policy, episodes, seed, |n| pb.set_position(n))?;
    pb.finish_and_clear();
    rec.write_jsonl(out)?;
    let cycles: usize = rec.episodes.iter().map(|e| e.cycles.len()).sum();
    println!(
        "{} episodes, {cycles} cycles recorded to {}",
        rec.episodes.len(),
        out.display()
    );
    Ok(())
}
