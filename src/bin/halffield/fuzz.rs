//! `halffield fuzz`: the seeded fuzz and soak harness ([`halffield::hfo::fuzz`]) from the command
//! line: random tasks, actions and reset/step interleavings on `Env` and `VecEnv`, every invariant
//! checked after every step. Exits non-zero if any invariant broke or anything panicked.

use anyhow::{Result, bail};

use halffield::hfo::fuzz::{self, FuzzConfig};

/// The arguments of `halffield fuzz`.
#[derive(clap::Args)]
pub struct FuzzArgs {
    /// Env steps to run (a `VecEnv` step of n envs counts n); the last case is always finished.
    #[arg(long, default_value_t = 1_000_000)]
    pub steps: u64,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run only this case of the seed (the reproducer a violation prints).
    #[arg(long)]
    pub case: Option<u64>,
    /// Longest case, in `step`/`reset` calls (at least 21).
    #[arg(long, default_value_t = 3_000)]
    pub max_case_calls: u64,
    /// Print a progress line to stderr every this many seconds (0 = never).
    #[arg(long, default_value_t = 60)]
    pub progress: u64,
    /// JSON output (the whole report).
    #[arg(long)]
    pub json: bool,
}

/// Runs `halffield fuzz`.
pub fn run(a: FuzzArgs) -> Result<()> {
    if a.steps == 0 && a.case.is_none() {
        bail!("--steps must be at least 1");
    }
    if a.max_case_calls < 21 {
        bail!(
            "--max-case-calls must be at least 21, got {}",
            a.max_case_calls
        );
    }
    let cfg = FuzzConfig {
        seed: a.seed,
        steps: a.steps,
        case: a.case,
        max_case_calls: a.max_case_calls,
    };
    let mut last = std::time::Instant::now();
    let rep = fuzz::run(&cfg, |r| {
        if a.progress > 0 && last.elapsed().as_secs() >= a.progress {
            last = std::time::Instant::now();
            eprintln!(
                "fuzz: {} steps, {} cases, {} violations, {:.0} s, {:.0} steps/s, rss {} KiB",
                r.steps,
                r.cases,
                r.violation_count,
                r.seconds,
                r.steps as f64 / r.seconds.max(1e-9),
                fuzz::resident_kib()
            );
        }
    });
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rep)?);
    } else {
        println!(
            "seed {}  cases {}  steps {}  step calls {}  resets {}  episodes {}  vec-env cases {}",
            rep.seed,
            rep.cases,
            rep.steps,
            rep.step_calls,
            rep.resets,
            rep.episodes,
            rep.vec_env_cases
        );
        println!(
            "typed errors {}  rejected tasks {}  determinism checks {}  panics {}  violations {}",
            rep.typed_errors,
            rep.rejected_tasks,
            rep.determinism_checks,
            rep.panics,
            rep.violation_count
        );
        println!(
            "time {:.1} s ({:.0} steps/s)  resident memory: start {} KiB, after the first case {} KiB, end {} KiB",
            rep.seconds,
            rep.steps as f64 / rep.seconds.max(1e-9),
            rep.rss_start_kib,
            rep.rss_warm_kib,
            rep.rss_end_kib
        );
        for v in &rep.violations {
            println!("VIOLATION {v}");
        }
    }
    if rep.violation_count > 0 {
        bail!(
            "{} invariant violations ({} panics)",
            rep.violation_count,
            rep.panics
        );
    }
    Ok(())
}
