//! `halffield bench`: env-only throughput (features included) of K envs on J threads.

use std::time::Instant;

use anyhow::{Result, bail};

use crate::util::{load_task, policy};
use halffield::agents::{self, PolicyInput};
use halffield::hfo::{Action, VecEnv};
use halffield::seed::{Seed, Stream};

/// The arguments of `halffield bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Task.
    #[arg(long, default_value = "empty-goal")]
    pub task: String,
    /// Policy (random, noop, chase, …).
    #[arg(long, default_value = "random")]
    pub policy: String,
    /// Total agent steps over all envs.
    #[arg(long, default_value_t = 2_000_000)]
    pub steps: u64,
    /// Number of envs.
    #[arg(long, default_value_t = 1)]
    pub envs: usize,
    /// Worker threads (needs the `parallel` feature for more than 1).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// JSON output.
    #[arg(long)]
    pub json: bool,
}

/// Runs `halffield bench`.
pub fn run(a: BenchArgs) -> Result<()> {
    cmd_bench(
        &a.task, &a.policy, a.steps, a.envs, a.threads, a.seed, a.json,
    )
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
    let mut v = VecEnv::new(&t, envs, threads)?;
    let mut policies: Vec<Box<dyn agents::Policy>> = (0..envs)
        .map(|_| policy(policy_name))
        .collect::<Result<_>>()?;
    let mut rngs: Vec<_> = (0..envs)
        .map(|i| Seed(seed).stream(Stream::Policy, i as u64))
        .collect();
    v.reset(Some(seed))?;
    let agents_per_env = v.envs()[0].agent_ids().len();
    let dim = v.envs()[0].obs_dim();
    let mut actions = vec![Action::NoOp; envs * agents_per_env];
    let rounds = steps.div_ceil(envs as u64);
    // The random policy ignores the state, so its actions are drawn before timing and the timed
    // loop is the env alone (stepping, features, rewards), which is what "env-only" means. Other
    // policies read the state and run between the steps on the calling thread.
    let table: Vec<Action> = if policy_name == "random" {
        let n = 4096usize.max(envs) * agents_per_env;
        let input = PolicyInput::for_agent(&v.envs()[0], 0, &[])?;
        (0..n)
            .map(|k| {
                let e = k % envs;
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
                let obs = &v.obs()[e * v.obs_per_env()..e * v.obs_per_env() + dim];
                let input = PolicyInput::for_agent(env, 0, obs)?;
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
