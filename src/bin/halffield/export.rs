//! `halffield export`: a recording as rcssserver's text game log (v5).

use std::path::PathBuf;

use anyhow::{Context, Result};

/// The arguments of `halffield export`.
#[derive(clap::Args)]
pub struct ExportArgs {
    /// Recording.
    #[arg(long)]
    pub recording: PathBuf,
    /// Output `.rcg`.
    #[arg(long)]
    pub out: PathBuf,
    /// File with the header parameter lines (default: the oracle's HFO header).
    #[arg(long)]
    pub header: Option<PathBuf>,
}

/// Runs `halffield export`.
pub fn run(a: ExportArgs) -> Result<()> {
    cmd_export(&a.recording, &a.out, a.header.as_deref())
}

fn cmd_export(
    recording: &std::path::Path,
    out: &std::path::Path,
    header: Option<&std::path::Path>,
) -> Result<()> {
    let rec = halffield::logs::recording::Recording::read_jsonl(recording)?;
    let params = match header {
        Some(p) => {
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?
        }
        None => halffield::logs::rcg::DEFAULT_RCG_HEADER.to_string(),
    };
    rec.write_rcg(out, &params)?;
    println!(
        "{} cycles exported to {}",
        rec.states().count(),
        out.display()
    );
    Ok(())
}
