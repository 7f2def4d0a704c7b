//! `halffield tasks`: the presets and their settings, one as TOML, or a task's feature table.

use anyhow::Result;

use crate::util::load_task;
use halffield::hfo::PRESETS;
use halffield::hfo::features::feature_names;
use halffield::hfo::{Env, TaskConfig};

/// The arguments of `halffield tasks`.
#[derive(clap::Args)]
pub struct TasksArgs {
    /// Print one task as TOML (a starting point for `--task FILE.toml`).
    #[arg(long)]
    pub toml: Option<String>,
    /// Print the feature table (index → name → range) of a task.
    #[arg(long)]
    pub features: Option<String>,
    /// JSON output.
    #[arg(long)]
    pub json: bool,
}

/// Runs `halffield tasks`.
pub fn run(a: TasksArgs) -> Result<()> {
    cmd_tasks(a.toml, a.features, a.json)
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
