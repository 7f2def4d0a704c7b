//! End-to-end learner throughput, one thread against `--threads 2`, back to back: the default
//! (fast) config of HA-PPO on `empty-goal`, `UPDATES` updates (16 envs × 128 steps each) per run,
//! runs alternating 1, 2, 1, 2, … `ROUNDS` times so that both see the same machine load. Prints
//! env steps/s (the `steps_per_sec` column of `metrics.csv` after the last update), the seconds
//! of rollout and of update, the ratio, the load average before and after, Amdahl's ceiling from
//! the one-thread run's share of time in the gradient shards (`shard_secs`), and checks that the
//! two thread counts trained bit-identical networks.
//!
//! `cargo run --release --all-features --example train_bench [UPDATES] [ROUNDS]` (defaults 12, 3)

use halffield::hfo::TaskConfig;
use halffield::learn::train::{RowTrainer, Trainer};
use halffield::learn::{Algo, Config};

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// (steps/s, rollout s, update s, networks, shard s)
fn run(threads: usize, updates: u64) -> (f64, f64, f64, halffield::learn::agent::Agent, f64) {
    let cfg = Config {
        threads,
        total_steps: updates * 16 * 128,
        eval_episodes: 0,
        ..Config::fast(Algo::HaPpo)
    };
    let task = TaskConfig::preset("empty-goal").expect("preset");
    let mut t = Trainer::new(cfg, task).expect("trainer");
    let (mut roll, mut learn, mut sps, mut shards) = (0.0, 0.0, 0.0, 0.0);
    while !t.done() {
        let m = t.iterate().expect("update");
        roll += m.rollout_secs;
        learn += m.learn_secs;
        shards += m.shard_secs;
        sps = m.steps_per_sec;
    }
    (sps, roll, learn, t.agent, shards)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let updates: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(12);
    let rounds: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(3);
    println!("load average before: {}", loadavg());
    let mut ratios = Vec::new();
    for r in 0..rounds {
        let (s1, r1, l1, a1, sh1) = run(1, updates);
        let (s2, r2, l2, a2, _) = run(2, updates);
        let same = a1 == a2;
        // Amdahl's ceiling from the one-thread run: the shards halve, the rest stays serial
        // (the rollout counted as serial, although its env steps also use the second thread).
        let total = r1 + l1;
        println!(
            "round {r}, one thread: shards {:.0} % of the wall time, ceiling for 2 threads {:.2}×",
            100.0 * sh1 / total,
            total / (total - sh1 / 2.0)
        );
        println!(
            "round {r}: 1 thread {s1:.0} steps/s (rollout {r1:.2} s, update {l1:.2} s); \
             2 threads {s2:.0} steps/s (rollout {r2:.2} s, update {l2:.2} s); \
             ratio {:.2}; networks bit-identical: {same}; load {}",
            s2 / s1,
            loadavg()
        );
        assert!(same, "thread count changed the trained networks");
        ratios.push(s2 / s1);
    }
    ratios.sort_by(|a, b| a.total_cmp(b));
    println!(
        "median ratio (2 threads / 1 thread, env steps/s) over {rounds} rounds: {:.2}",
        ratios[ratios.len() / 2]
    );
}
