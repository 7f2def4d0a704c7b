//! The `halffield` command line: evaluate, benchmark, list tasks, replay HFO traces.
//!
//! With no arguments it runs the main job on built-in defaults: train HA-PPO on `empty-goal`
//! (the `learn` feature, on by default), evaluate it for 1,000 episodes and write the run report
//! (learning curve, heatmap, video, `report.md`) into a fresh `runs/ha-ppo-empty-goal-seed0*`
//! directory. Without `learn` it evaluates the `chase` baseline instead.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use halffield::agents::{self, PolicyInput};
use halffield::eval::{EvalReport, evaluate};
use halffield::hfo::features::feature_names;
use halffield::hfo::tasks::PRESETS;
use halffield::hfo::{Action, Env, StepMode, TaskConfig, VecEnv};
use halffield::seed::{Seed, Stream};

#[cfg(feature = "learn")]
mod learn_cli;
mod media;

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
    Eval {
        /// Task preset (see `halffield tasks`) or a TOML file [default: empty-goal; with
        /// `--checkpoint`: the task it was trained on].
        #[arg(long)]
        task: Option<String>,
        /// Built-in policy: random, noop, chase, chase-corner, shoot-move, dribble-shoot, dribbleto-kickto, handcoded.
        #[arg(long, default_value = "chase")]
        policy: String,
        /// Episodes.
        #[arg(long, default_value_t = 1000)]
        episodes: u64,
        /// Root seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Step semantics: hfo or clean.
        #[arg(long)]
        step_mode: Option<String>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// Evaluate a trained agent from this checkpoint (`train`'s latest.json / best.json) on
        /// the task it was trained on, instead of `--policy` (needs the `learn` feature).
        #[arg(long)]
        checkpoint: Option<PathBuf>,
        /// With `--checkpoint`: act greedily (mode of the policy) instead of sampling.
        #[arg(long)]
        greedy: bool,
    },
    /// Train a learner (ppo, h-ppo, pappo, ha-ppo) on a task; needs the `learn` feature.
    Train {
        /// Algorithm: ppo, h-ppo, pappo, ha-ppo.
        #[arg(long, default_value = "ha-ppo")]
        algo: String,
        /// Task preset or TOML file.
        #[arg(long, default_value = "empty-goal")]
        task: String,
        /// Total env steps (overrides the config).
        #[arg(long)]
        steps: Option<u64>,
        /// Root seed (overrides the config).
        #[arg(long)]
        seed: Option<u64>,
        /// Hyper-parameter preset: `fast` (default, minutes-scale) or `paper` (seed 000 Table V).
        #[arg(long, default_value = "fast")]
        preset: String,
        /// A TOML file of hyper-parameters over the preset (keys as in the run's config.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Resume from a checkpoint (its config and task; `--steps` may raise the budget).
        #[arg(long)]
        resume: Option<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Learning curves of several `train` runs in one PNG (runs of one algorithm are pooled:
    /// mean success, Wilson 95 % band); needs the `learn` and `render` features.
    Curves {
        /// Run directories (each with config.toml and metrics.jsonl).
        #[arg(required = true)]
        runs: Vec<PathBuf>,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        /// Title.
        #[arg(long, default_value = "SUCCESS RATE DURING TRAINING")]
        title: String,
    },
    /// List the task presets and their settings.
    Tasks {
        /// Print one task as TOML (a starting point for `--task FILE.toml`).
        #[arg(long)]
        toml: Option<String>,
        /// Print the feature table (index → name → range) of a task.
        #[arg(long)]
        features: Option<String>,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
    /// Replay HFO API calls (one per line, e.g. `Dash(100,142.881)`) from recorded episode starts and
    /// write a per-cycle CSV with the oracle traces' columns, hidden steps included.
    Trace {
        /// Task (one offense agent).
        #[arg(long, default_value = "empty-goal")]
        task: String,
        /// File of HFO calls, one per line (`#` comments; `HiddenNoop` lines are skipped).
        #[arg(long)]
        actions: PathBuf,
        /// A recorded trace (ours or HFO's CSV): each episode starts from its first recorded state.
        #[arg(long)]
        init_from: Option<PathBuf>,
        /// Zero every noise source (HFO's --deterministic).
        #[arg(long)]
        deterministic: bool,
        /// Root seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Also write the agent's features per row (`low` or `high`) as columns f0, f1, ….
        #[arg(long)]
        features: Option<String>,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
    },
    /// Env-only throughput (features included) with a policy, over K envs on J threads.
    Bench {
        /// Task.
        #[arg(long, default_value = "empty-goal")]
        task: String,
        /// Policy (random, noop, chase, …).
        #[arg(long, default_value = "random")]
        policy: String,
        /// Total agent steps over all envs.
        #[arg(long, default_value_t = 2_000_000)]
        steps: u64,
        /// Number of envs.
        #[arg(long, default_value_t = 1)]
        envs: usize,
        /// Worker threads (needs the `parallel` feature for more than 1).
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Root seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
    /// Record episodes of a policy to a versioned JSON-lines file (replayable, reproducible).
    Record {
        /// Task preset or TOML file.
        #[arg(long, default_value = "empty-goal")]
        task: String,
        /// Built-in policy.
        #[arg(long, default_value = "chase")]
        policy: String,
        /// Episodes.
        #[arg(long, default_value_t = 10)]
        episodes: u64,
        /// Root seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output file (JSON lines).
        #[arg(long)]
        out: PathBuf,
    },
    /// Render episodes (a recording, or live from task + policy + seed) to a PNG sequence
    /// (`--out DIR`), an animated GIF (`.gif`) or an H.264 MP4 (`.mp4`).
    Render {
        /// Recording to replay (else the episodes are simulated live).
        #[arg(long)]
        recording: Option<PathBuf>,
        /// Task (live mode).
        #[arg(long, default_value = "empty-goal")]
        task: String,
        /// Policy (live mode).
        #[arg(long, default_value = "chase")]
        policy: String,
        /// Episodes (live mode).
        #[arg(long, default_value_t = 1)]
        episodes: u64,
        /// Root seed (live mode).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output: a directory (PNG sequence), FILE.gif or FILE.mp4.
        #[arg(long)]
        out: PathBuf,
        /// Frames per second of the video (HFO runs 10 cycles/s).
        #[arg(long, default_value_t = 10.0)]
        fps: f64,
        /// Frame width, px.
        #[arg(long, default_value_t = 640)]
        width: u32,
        /// Frame height, px.
        #[arg(long, default_value_t = 416)]
        height: u32,
        /// Trail length in cycles (0 = none).
        #[arg(long, default_value_t = 0)]
        trail: usize,
        /// Show the whole pitch instead of the HFO half.
        #[arg(long)]
        full_field: bool,
        /// H.264 bitrate, kbit/s.
        #[arg(long, default_value_t = 2000)]
        kbps: u32,
        /// Anti-aliasing: auto (MSAA on GPUs, feathering on CPU adapters), msaa, feather, none.
        #[arg(long, default_value = "auto")]
        aa: String,
    },
    /// Position-distribution heatmap (PNG + CSV of the bins beside it).
    Heatmap {
        /// Recordings to pool (else episodes are simulated live).
        #[arg(long)]
        recording: Vec<PathBuf>,
        /// Task (live mode).
        #[arg(long, default_value = "empty-goal")]
        task: String,
        /// Policy (live mode).
        #[arg(long, default_value = "chase")]
        policy: String,
        /// Episodes (live mode).
        #[arg(long, default_value_t = 1000)]
        episodes: u64,
        /// Root seed (live mode).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// What to count: agent, ball, goalie, offense or defense.
        #[arg(long, default_value = "agent")]
        entity: String,
        /// Bin size, m.
        #[arg(long, default_value_t = 1.0)]
        bin: f64,
        /// Output PNG (the CSV goes beside it with the extension `.csv`).
        #[arg(long)]
        out: PathBuf,
        /// Figure width, px.
        #[arg(long, default_value_t = 800)]
        width: u32,
        /// Figure height, px.
        #[arg(long, default_value_t = 640)]
        height: u32,
        /// Title (default: task, policy, entity, episodes).
        #[arg(long)]
        title: Option<String>,
    },
    /// Watch a live match (`--task`, `--policy`) or a recording (`--recording`) in a window;
    /// needs the `viewer` feature. Press H in the window for the keyboard shortcuts.
    View(ViewArgs),
    /// Export a recording as rcssserver's text game log (v5), for rcssmonitor / soccerwindow2.
    Export {
        /// Recording.
        #[arg(long)]
        recording: PathBuf,
        /// Output `.rcg`.
        #[arg(long)]
        out: PathBuf,
        /// File with the header parameter lines (default: the oracle's HFO header).
        #[arg(long)]
        header: Option<PathBuf>,
    },
}

fn load_task(name: &str) -> Result<TaskConfig> {
    if let Some(t) = TaskConfig::preset(name) {
        return Ok(t);
    }
    let path = PathBuf::from(name);
    if path.exists() {
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        return TaskConfig::from_toml_str(&text)
            .map_err(|e| anyhow::anyhow!("invalid task file {}: {e}", path.display()));
    }
    bail!(
        "unknown task `{name}`: use one of {} or NvM (e.g. 2v1), or a TOML file",
        PRESETS.join(", ")
    )
}

fn policy(name: &str) -> Result<Box<dyn agents::Policy>> {
    agents::builtin(name).ok_or_else(|| {
        anyhow::anyhow!(
            "unknown policy `{name}`: built-in policies are {}",
            agents::BUILTIN.join(", ")
        )
    })
}

fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} {what} [{{bar:40}}] {{pos}}/{{len}} ({{per_sec}}, eta {{eta}})"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb
}

fn print_eval(r: &EvalReport) {
    println!("task {}  policy {}  seed {}", r.task, r.policy, r.seed);
    println!(
        "episodes {}  goals {}  success rate {:.4}  wilson95 [{:.4}, {:.4}]",
        r.episodes, r.goals, r.success_rate, r.wilson95[0], r.wilson95[1]
    );
    println!(
        "avg steps to goal {:.1}  avg episode steps {:.1}",
        r.avg_steps_to_goal, r.avg_episode_steps
    );
    let counts: Vec<String> = r
        .status_counts
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    println!("statuses: {}", counts.join(", "));
    println!("{:.0} steps/s", r.steps_per_second);
}

fn cmd_eval(
    task: &str,
    policy_name: &str,
    episodes: u64,
    seed: u64,
    step_mode: Option<String>,
    json: bool,
) -> Result<()> {
    if episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let mut t = load_task(task)?;
    if let Some(m) = step_mode {
        t.step_mode = match m.as_str() {
            "hfo" => StepMode::Hfo,
            "clean" => StepMode::Clean,
            other => bail!("unknown step mode `{other}` (hfo or clean)"),
        };
    }
    let mut p = policy(policy_name)?;
    let mut env = agents::make_env(t)?;
    let pb = if json {
        ProgressBar::hidden()
    } else {
        bar(episodes, "episodes")
    };
    let r = evaluate(&mut env, p.as_mut(), policy_name, episodes, seed, |n| {
        pb.set_position(n)
    })?;
    pb.finish_and_clear();
    if json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print_eval(&r);
    }
    Ok(())
}

fn cmd_tasks(toml: Option<String>, features: Option<String>, json: bool) -> Result<()> {
    if let Some(name) = toml {
        print!("{}", load_task(&name)?.to_toml());
        return Ok(());
    }
    if let Some(name) = features {
        let t = load_task(&name)?;
        let env = Env::new(t.clone())?;
        let spec = env.observation_spec();
        let names = feature_names(spec.set, spec.teammates, spec.opponents);
        if json {
            println!("{}", serde_json::to_string_pretty(&names)?);
        } else {
            println!(
                "{} features ({:?}, {} teammates, {} opponents)",
                names.len(),
                spec.set,
                spec.teammates,
                spec.opponents
            );
            for f in names {
                println!("{:>3}  {:<32} [{}, {}]", f.index, f.name, f.min, f.max);
            }
        }
        return Ok(());
    }
    let names: Vec<String> = PRESETS
        .iter()
        .map(|s| s.to_string())
        .chain(["1v1", "2v1", "2v2", "3v3", "4v4"].map(String::from))
        .collect();
    let tasks: Vec<TaskConfig> = names.iter().filter_map(|n| TaskConfig::preset(n)).collect();
    if json {
        println!("{}", serde_json::to_string_pretty(&tasks)?);
        return Ok(());
    }
    println!(
        "{:<20} {:>5} {:>5} {:>7} {:>9} {:>11} {:<16} {:<9} description",
        "task", "off", "def", "frames", "untouched", "ball x", "reward", "fullstate"
    );
    for t in &tasks {
        let h = &t.sim.hfo;
        println!(
            "{:<20} {:>5} {:>5} {:>7} {:>9} {:>5.2}–{:<5.2} {:<16} {:<9} {}",
            t.name,
            t.offense_agents + t.offense_npcs,
            t.defense_agents + t.defense_npcs,
            h.max_trial_time,
            h.max_untouched_time,
            h.ball_x_min,
            h.ball_x_max,
            format!("{:?}", t.reward),
            if t.fullstate { "on" } else { "off" },
            t.description
        );
    }
    println!(
        "\nAny NvM (N = 1–10 offense, M = 0–11 defense) is a preset too. `halffield tasks --toml NAME` prints one as TOML.\n\
         fullstate = HFO's --fullstate: on, the scripted players decide on the exact state; off, on what HFO's\n\
         NPCs perceive (see messages). The agent's own features are full-state in both."
    );
    Ok(())
}

/// FNV-1a over the bit patterns of every env's state: equal for any thread count.
fn checksum(v: &VecEnv) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for env in v.envs() {
        if let Some(s) = env.state() {
            eat(s.time);
            eat(s.ball.pos.x.to_bits());
            eat(s.ball.pos.y.to_bits());
            for p in &s.players {
                eat(p.pos.x.to_bits());
                eat(p.pos.y.to_bits());
                eat(p.body.to_bits());
                eat(p.stamina.to_bits());
            }
        }
    }
    h
}

#[allow(clippy::too_many_arguments, reason = "one argument per CLI flag")]
fn cmd_bench(
    task: &str,
    policy_name: &str,
    steps: u64,
    envs: usize,
    threads: usize,
    seed: u64,
    json: bool,
) -> Result<()> {
    if steps == 0 || envs == 0 {
        bail!("--steps and --envs must be at least 1");
    }
    if threads > 1 && !cfg!(feature = "parallel") {
        bail!(
            "--threads {threads} needs the `parallel` feature: cargo run --release --features parallel -- bench …"
        );
    }
    let t = load_task(task)?;
    let mut v = agents::make_vec_env(&t, envs, threads)?;
    let mut policies: Vec<Box<dyn agents::Policy>> = (0..envs)
        .map(|_| policy(policy_name))
        .collect::<Result<_>>()?;
    let mut rngs: Vec<_> = (0..envs)
        .map(|i| Seed(seed).stream(Stream::Policy, i as u64))
        .collect();
    v.reset(seed)?;
    let agents_per_env = v.envs()[0].agent_ids().len();
    let dim = v.envs()[0].obs_dim();
    let mut actions = vec![Action::NoOp; envs * agents_per_env];
    let rounds = steps.div_ceil(envs as u64);
    // The random policy ignores the state, so its actions are drawn before timing and the timed
    // loop is the env alone (stepping, features, rewards), which is what "env-only" means. Other
    // policies read the state and run between the steps on the calling thread.
    let table: Vec<Action> = if policy_name == "random" {
        let n = 4096usize.max(envs) * agents_per_env;
        let dummy = halffield::sim::MatchState::clone(v.envs()[0].state().expect("reset"));
        let cfg = v.envs()[0].sim().expect("reset").config().clone();
        (0..n)
            .map(|k| {
                let e = k % envs;
                let input = PolicyInput {
                    obs: &[],
                    state: &dummy,
                    config: &cfg,
                    me: 0,
                };
                policies[e].act(&input, &mut rngs[e])
            })
            .collect()
    } else {
        Vec::new()
    };
    let t0 = Instant::now();
    for round in 0..rounds {
        if table.is_empty() {
            for (e, env) in v.envs().iter().enumerate() {
                let m = env.sim().expect("reset");
                let me = m.state().index_of(env.agent_ids()[0]).unwrap_or(0);
                let obs = &v.obs()[e * v.obs_per_env()..e * v.obs_per_env() + dim];
                let input = PolicyInput {
                    obs,
                    state: m.state(),
                    config: m.config(),
                    me,
                };
                actions[e * agents_per_env] = policies[e].act(&input, &mut rngs[e]);
            }
        } else {
            let n = envs * agents_per_env;
            let start = (round as usize * n) % (table.len() - n + 1);
            actions.copy_from_slice(&table[start..start + n]);
        }
        v.step(&actions)?;
    }
    let secs = t0.elapsed().as_secs_f64();
    let total = rounds * envs as u64;
    let sps = total as f64 / secs;
    let sum = checksum(&v);
    if json {
        let out = serde_json::json!({
            "task": t.name, "policy": policy_name, "envs": envs, "threads": threads, "steps": total,
            "seconds": secs, "steps_per_second": sps, "ns_per_step": 1e9 / sps, "checksum": format!("{sum:016x}"),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{} / {}: {total} steps over {envs} envs on {threads} thread(s) in {secs:.2} s: {sps:.0} steps/s ({:.0} ns/step), checksum {sum:016x}",
            t.name,
            policy_name,
            1e9 / sps
        );
    }
    Ok(())
}

/// Writes `text` to `path` through a temporary file in the same directory, so that a failed run
/// never leaves a partial file that looks complete.
fn write_atomic(path: &std::path::Path, text: &str) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| anyhow::anyhow!("{} is not a file path", path.display()))?;
    let tmp = dir.join(format!(".{}.partial", name.to_string_lossy()));
    std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move the output to {}", path.display()))?;
    Ok(())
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
        Some(p) => halffield::trace::read_trace(p)?,
        None => Vec::new(),
    };
    let set = match features {
        None => None,
        Some("low") => Some(halffield::hfo::FeatureSet::Low),
        Some("high") => Some(halffield::hfo::FeatureSet::High),
        Some(other) => bail!("--features takes `low` or `high`, not `{other}`"),
    };
    let unum = Env::new(t.clone())?.agent_ids()[0].unum;
    let rows = halffield::trace::replay(t, seed, &acts, &texts, &init, set, [0.0; 4])?;
    write_atomic(out, &halffield::trace::write_csv(&rows, unum))?;
    println!(
        "{} rows ({} actions) written to {}",
        rows.len(),
        acts.len(),
        out.display()
    );
    Ok(())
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
    let rec = halffield::recording::record(t, policy, episodes, seed, |n| pb.set_position(n))?;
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

fn cmd_export(
    recording: &std::path::Path,
    out: &std::path::Path,
    header: Option<&std::path::Path>,
) -> Result<()> {
    let rec = halffield::recording::Recording::read_jsonl(recording)?;
    let params = match header {
        Some(p) => {
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?
        }
        None => halffield::recording::DEFAULT_RCG_HEADER.to_string(),
    };
    rec.write_rcg(out, &params)?;
    println!(
        "{} cycles exported to {}",
        rec.states().count(),
        out.display()
    );
    Ok(())
}

/// The arguments of `halffield view`.
#[derive(clap::Args)]
#[cfg_attr(not(feature = "viewer"), allow(dead_code))]
struct ViewArgs {
    /// Recording to replay (else a live match of `--task` and `--policy`).
    #[arg(long)]
    recording: Option<PathBuf>,
    /// Task preset or TOML file (live).
    #[arg(long, default_value = "against-keeper")]
    task: String,
    /// Policy of the offense agents (live): chase, chase-corner, handcoded, shoot-move, dribble-shoot, dribbleto-kickto, random, noop, or checkpoint:PATH (a `train` checkpoint, `learn` feature).
    #[arg(long, default_value = "handcoded")]
    policy: String,
    /// Policy of the defense agents, if the task has any (live).
    #[arg(long, default_value = "chase")]
    defense_policy: String,
    /// Root seed (live); R in the window starts the next one.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Initial speed: 0.25, 0.5, 1 (real time, 10 cycles/s), 2, 4, 8, 16, 32 or max.
    #[arg(long, default_value = "1")]
    speed: String,
    /// Window size WIDTHxHEIGHT (logical pixels).
    #[arg(long, default_value = "1280x800")]
    size: String,
    /// Save the last frame drawn as PNG (with --exit-after-frames).
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Close the window after this many frames.
    #[arg(long)]
    exit_after_frames: Option<u64>,
    /// Print frame-time statistics when the window closes.
    #[arg(long)]
    stats: bool,
    /// Do not wait for the display refresh (measures the frame time at full speed).
    #[arg(long)]
    no_vsync: bool,
}

#[cfg(feature = "viewer")]
fn cmd_view(a: ViewArgs) -> Result<()> {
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

fn main() -> Result<()> {
    let cli = Cli::parse();
    let r = match cli.command {
        #[cfg(feature = "learn")]
        None => learn_cli::main_job(),
        #[cfg(not(feature = "learn"))]
        None => {
            println!(
                "halffield: built without the `learn` feature, so the main job (training HA-PPO on \
                 `empty-goal`) is not available; evaluating the `chase` baseline on `empty-goal` \
                 (1,000 episodes) instead. See `halffield --help`."
            );
            cmd_eval("empty-goal", "chase", 1000, 0, None, false)
        }
        Some(Cmd::Eval {
            task,
            policy,
            episodes,
            seed,
            step_mode,
            json,
            checkpoint,
            greedy,
        }) => match checkpoint {
            #[cfg(feature = "learn")]
            Some(ck) => learn_cli::eval(
                &ck,
                task.as_deref().map(load_task).transpose()?,
                episodes,
                seed,
                greedy,
                json,
            ),
            #[cfg(not(feature = "learn"))]
            Some(_) => {
                let _ = greedy;
                bail!(
                    "`eval --checkpoint` needs the learning module: build with `--features learn` (cargo run --release --features learn -- eval --checkpoint …)"
                )
            }
            None => cmd_eval(
                task.as_deref().unwrap_or("empty-goal"),
                &policy,
                episodes,
                seed,
                step_mode,
                json,
            ),
        },
        #[cfg(feature = "learn")]
        Some(Cmd::Train {
            algo,
            task,
            steps,
            seed,
            preset,
            config,
            resume,
            out,
        }) => learn_cli::train(learn_cli::TrainArgs {
            algo,
            task: load_task(&task)?,
            steps,
            seed,
            preset,
            config,
            resume,
            out,
        }),
        #[cfg(not(feature = "learn"))]
        Some(Cmd::Train { .. }) => bail!(
            "`train` needs the learning module: build with `--features learn` (cargo run --release --features learn -- train …)"
        ),
        #[cfg(all(feature = "learn", feature = "render"))]
        Some(Cmd::Curves { runs, out, title }) => learn_cli::curves(&runs, &out, &title),
        #[cfg(not(all(feature = "learn", feature = "render")))]
        Some(Cmd::Curves { .. }) => {
            bail!("`curves` needs the `learn` and `render` features (both on by default)")
        }
        Some(Cmd::Tasks {
            toml,
            features,
            json,
        }) => cmd_tasks(toml, features, json),
        Some(Cmd::Trace {
            task,
            actions,
            init_from,
            deterministic,
            seed,
            features,
            out,
        }) => cmd_trace(
            &task,
            &actions,
            init_from.as_deref(),
            deterministic,
            seed,
            features.as_deref(),
            &out,
        ),
        Some(Cmd::Bench {
            task,
            policy,
            steps,
            envs,
            threads,
            seed,
            json,
        }) => cmd_bench(&task, &policy, steps, envs, threads, seed, json),
        Some(Cmd::Record {
            task,
            policy,
            episodes,
            seed,
            out,
        }) => cmd_record(&task, &policy, episodes, seed, &out),
        Some(Cmd::Render {
            recording,
            task,
            policy,
            episodes,
            seed,
            out,
            fps,
            width,
            height,
            trail,
            full_field,
            kbps,
            aa,
        }) => media::cmd_render(media::RenderArgs {
            recording,
            task,
            policy,
            episodes,
            seed,
            out,
            fps,
            width,
            height,
            trail,
            full_field,
            kbps,
            aa,
        }),
        Some(Cmd::Heatmap {
            recording,
            task,
            policy,
            episodes,
            seed,
            entity,
            bin,
            out,
            width,
            height,
            title,
        }) => media::cmd_heatmap(media::HeatmapArgs {
            recording,
            task,
            policy,
            episodes,
            seed,
            entity,
            bin,
            out,
            width,
            height,
            title,
        }),
        Some(Cmd::Export {
            recording,
            out,
            header,
        }) => cmd_export(&recording, &out, header.as_deref()),
        #[cfg(feature = "viewer")]
        Some(Cmd::View(args)) => cmd_view(args),
        #[cfg(not(feature = "viewer"))]
        Some(Cmd::View(_)) => bail!(
            "built without the viewer feature: cargo run --release --features viewer -- view …"
        ),
    };
    std::io::stdout().flush().ok();
    r
}
