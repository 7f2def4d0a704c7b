//! `halffield trace`: replay HFO API calls from recorded episode starts into a per-cycle CSV.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};

use crate::util::load_task;
use halffield::hfo::{Action, Env};

/// The arguments of `halffield trace`.
#[derive(clap::Args)]
pub struct TraceArgs {
    /// Task (one offense agent).
    #[arg(long, default_value = "empty-goal")]
    pub task: String,
    /// File of HFO calls, one per line (`#` comments; `HiddenNoop` lines are skipped).
    #[arg(long)]
    pub actions: PathBuf,
    /// A recorded trace (ours or HFO's CSV): each episode starts from its first recorded state.
    #[arg(long)]
    pub init_from: Option<PathBuf>,
    /// Zero every noise source (HFO's --deterministic).
    #[arg(long)]
    pub deterministic: bool,
    /// Root seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also write the agent's features per row (`low` or `high`) as columns f0, f1, ….
    #[arg(long)]
    pub features: Option<String>,
    /// Output CSV.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `halffield trace`.
pub fn run(a: TraceArgs) -> Result<()> {
    cmd_trace(
        &a.task,
        &a.actions,
        a.init_from.as_deref(),
        a.deterministic,
        a.seed,
        a.features.as_deref(),
        &a.out,
    )
}

fn cmd_trace(
    task: &str,
    actions: &std::path::Path,
    init_from: Option<&std::path::Path>,
    deterministic: bool,
    seed: u64,
    features: Option<&str>,
    out: &std::path::Path,
) -> Result<()> {
    let mut t = load_task(task)?;
    if deterministic {
        t.sim.deterministic = true;
    }
    let text = std::fs::read_to_string(actions)
        .with_context(|| format!("cannot read {}", actions.display()))?;
    let mut acts = Vec::new();
    let mut texts = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') || l == "HiddenNoop" {
            continue;
        }
        let a = Action::parse(l)
            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", actions.display(), i + 1))?;
        acts.push(a);
        texts.push(l.to_string());
    }
    if acts.is_empty() {
        bail!("{} holds no actions", actions.display());
    }
    let init = match init_from {
        Some(p) => {
            let rows = halffield::logs::trace::read_trace(p)?;
            if !rows.iter().any(|r| r.player.is_some()) {
                bail!("{} holds no recorded states to start from", p.display());
            }
            rows
        }
        None => Vec::new(),
    };
    let set = match features {
        None => None,
        Some("low") => Some(halffield::hfo::FeatureSet::Low),
        Some("high") => Some(halffield::hfo::FeatureSet::High),
        Some(other) => bail!("--features takes `low` or `high`, not `{other}`"),
    };
    let unum = Env::new(t.clone())?.agent_ids()[0].unum;
    let rows = halffield::logs::replay::replay(t, seed, &acts, &texts, &init, set, [0.0; 4])
        .with_context(|| match init_from {
            Some(p) => format!("replaying {} from {}", actions.display(), p.display()),
            None => format!("replaying {}", actions.display()),
        })?;
    halffield::fsio::write_atomic(
        out,
        halffield::logs::replay::write_csv(&rows, unum).as_bytes(),
    )?;
    println!(
        "{} rows ({} actions) written to {}",
        rows.len(),
        acts.len(),
        out.display()
    );
    Ok(())
}
