//! Crash safety of `train` (issue 16), with the built binary:
//! - two runs into one `--out` cannot overwrite each other: a live owner's `train.lock` makes a
//!   second `train` refuse with a clear error (and leave the owner's files alone); a lock left by a
//!   dead process (SIGKILL) is taken over; the lock is gone after a normal run;
//! - Ctrl-C (SIGINT) stops `train` with status 130 after a checkpoint, and `--resume` reaches the
//!   final checkpoint of an uninterrupted run bit for bit (networks, Adam, RNG, env snapshots),
//!   with the run and the resume on 1 or 2 threads, and the same metrics rows;
//! - SIGKILL at moments drawn from a seeded stream leaves `latest.json` loadable (or absent, before
//!   the first checkpoint), and `--resume` finishes with the same bits and whole metrics files (the
//!   rows written after the last checkpoint, and a half row, are cut by the resume).
#![cfg(feature = "learn")]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use halffield::learn::checkpoint::Checkpoint;
use halffield::seed::{Seed, Stream};

fn train(out: &std::path::Path, cfg: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_halffield"))
        .args([
            "train",
            "--algo",
            "ppo",
            "--task",
            "go-to-ball",
            "--steps",
            "256",
        ])
        .args(["--seed", "1", "--config"])
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn two_trains_into_one_out_refuse_and_a_stale_lock_is_taken_over() {
    let dir = std::env::temp_dir().join(format!("halffield-crash-{}", std::process::id()));
    let out = dir.join("run");
    std::fs::create_dir_all(&out).unwrap();
    let cfg = dir.join("small.toml");
    std::fs::write(
        &cfg,
        "num_envs = 2\nhorizon = 32\nminibatch = 32\nhidden = [8]\neval_episodes = 1\n\
         report_heatmap_episodes = 1\nreport_video_episodes = 1\n",
    )
    .unwrap();
    let lock = out.join("train.lock");
    // A live owner: this test process.
    std::fs::write(&lock, format!("{}\n", std::process::id())).unwrap();
    let o = train(&out, &cfg);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success(),
        "a second train into a locked --out ran"
    );
    assert!(
        err.contains("in use by another `train`") && err.contains(&std::process::id().to_string()),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&lock).unwrap().trim(),
        std::process::id().to_string(),
        "the refused run must not touch the owner's lock"
    );
    // A dead owner: a child that has exited.
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    std::fs::write(&lock, format!("{dead}\n")).unwrap();
    let o = train(&out, &cfg);
    assert!(
        o.status.success(),
        "stale lock not taken over: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!lock.exists(), "the lock outlived the run");
    assert!(out.join("latest.json").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// The tiny run of the resume tests: PPO on `go-to-ball`, 2 envs × 32 steps per update, 8 hidden
/// units, a checkpoint after every update, no report.
const SMALL: &str = "num_envs = 2\nhorizon = 32\nminibatch = 32\nhidden = [8]\neval_episodes = 0\n\
                     checkpoint_every = 1\n";
/// Its budget: 120 updates.
const STEPS: &str = "7680";

fn spawn_train(out: &Path, cfg: &Path, threads: &str) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_halffield"))
        .args(["train", "--algo", "ppo", "--task", "go-to-ball"])
        .args([
            "--steps",
            STEPS,
            "--seed",
            "5",
            "--threads",
            threads,
            "--config",
        ])
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn resume(out: &Path, threads: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_halffield"))
        .args(["train", "--threads", threads, "--resume"])
        .arg(out.join("latest.json"))
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// Everything of a checkpoint that decides the run's future, as text (serde_json writes every
/// float so that it reads back to the same bits): networks, normaliser, Adam, RNG, position, env
/// snapshots and tally. The config is left out (its `threads` differs between the runs compared,
/// which changes no result).
fn fingerprint(path: &Path) -> String {
    let ck = Checkpoint::load(path).unwrap_or_else(|e| panic!("{e}"));
    let t = ck.train.expect("training state");
    serde_json::to_string(&(
        &ck.agent, &t.adam, &t.rng, t.steps, t.updates, &t.envs, &t.tally,
    ))
    .unwrap()
}

/// metrics.csv without its timing columns (which measure the wall clock), and a check that it is
/// whole: a header, then one row per update 1, 2, …, each with the header's field count.
fn metrics_without_timing(out: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(text.ends_with('\n'), "metrics.csv ends in a half row");
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let timing = [
        "steps_per_sec",
        "secs",
        "rollout_secs",
        "learn_secs",
        "eval_secs",
        "shard_secs",
    ];
    let rows: Vec<Vec<String>> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), head.len(), "a row of metrics.csv: {l}");
            f.iter()
                .zip(&head)
                .filter(|(_, h)| !timing.contains(h))
                .map(|(v, _)| v.to_string())
                .collect()
        })
        .collect();
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(
            r[0],
            (i + 1).to_string(),
            "metrics.csv rows are not updates 1, 2, …"
        );
    }
    let jsonl = std::fs::read_to_string(out.join("metrics.jsonl")).unwrap();
    assert_eq!(jsonl.lines().count(), rows.len(), "metrics.jsonl rows");
    rows
}

fn small_cfg(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let cfg = dir.join("small.toml");
    std::fs::write(&cfg, SMALL).unwrap();
    cfg
}

/// The uninterrupted run (1 thread): its final fingerprint, its metrics and its wall time.
fn reference(dir: &Path, cfg: &Path) -> (String, Vec<Vec<String>>, Duration) {
    let out = dir.join("reference");
    let t = Instant::now();
    let o = spawn_train(&out, cfg, "1").wait_with_output().unwrap();
    let took = t.elapsed();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (
        fingerprint(&out.join("latest.json")),
        metrics_without_timing(&out),
        took,
    )
}

/// Waits (no time limit: a condition, not a timing) until the child has written its first
/// checkpoint, so that its Ctrl-C handler is installed.
fn wait_for_checkpoint(out: &Path, child: &mut std::process::Child) {
    while !out.join("latest.json").exists() {
        if let Some(st) = child.try_wait().unwrap() {
            panic!("train exited ({st}) before its first checkpoint");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

#[test]
fn ctrl_c_then_resume_reaches_the_uninterrupted_runs_weights_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("halffield-sigint-{}", std::process::id()));
    let cfg = small_cfg(&dir);
    let (want, want_metrics, _) = reference(&dir, &cfg);
    // Interrupted on 2 threads, resumed on 1, and the other way round.
    for (run_threads, resume_threads) in [("2", "1"), ("1", "2")] {
        let out = dir.join(format!("sigint-{run_threads}-{resume_threads}"));
        let mut child = spawn_train(&out, &cfg, run_threads);
        wait_for_checkpoint(&out, &mut child);
        // SAFETY: kill(2) on our own child's pid.
        unsafe {
            libc::kill(child.id() as libc::pid_t, libc::SIGINT);
        }
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(
            o.status.code(),
            Some(130),
            "Ctrl-C must stop train with status 130 after its checkpoint: {err}"
        );
        assert!(
            !out.join("train.lock").exists(),
            "the lock outlived the run"
        );
        let ck = Checkpoint::load(&out.join("latest.json")).unwrap();
        let stopped_at = ck.train.unwrap().updates;
        assert!(stopped_at < 120, "the run was not interrupted");
        eprintln!("Ctrl-C stopped the run at update {stopped_at} of 120");
        let o = resume(&out, resume_threads);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            fingerprint(&out.join("latest.json")) == want,
            "resumed after Ctrl-C at update {stopped_at} (threads {run_threads} then {resume_threads}): the final checkpoint differs from the uninterrupted run's"
        );
        assert_eq!(
            metrics_without_timing(&out),
            want_metrics,
            "metrics after the resume"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sigkill_at_random_moments_leaves_a_loadable_checkpoint_and_the_resume_finishes_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("halffield-sigkill-{}", std::process::id()));
    let cfg = small_cfg(&dir);
    let (want, want_metrics, took) = reference(&dir, &cfg);
    // Kill moments drawn from a seeded stream, uniform over 1.2 × the reference run's wall time
    // (so some land before the first checkpoint, some mid-run, some maybe after the end).
    let mut rng = Seed(16).stream(Stream::Policy, 0);
    for k in 0..4 {
        let delay = took.mul_f64(rng.uniform(0.0, 1.2));
        let out = dir.join(format!("kill-{k}"));
        let mut child = spawn_train(&out, &cfg, "2");
        std::thread::sleep(delay);
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let latest = out.join("latest.json");
        eprintln!(
            "kill {k} after {delay:?} (reference {took:?}): checkpoint {}, {} metrics rows",
            Checkpoint::load(&latest).map_or("none".to_string(), |c| format!(
                "at update {}",
                c.train.map_or(0, |t| t.updates)
            )),
            std::fs::read_to_string(out.join("metrics.csv"))
                .map_or(0, |t| t.lines().count().saturating_sub(1))
        );
        let o = if latest.exists() {
            // The last checkpoint loads (atomic write) and the run resumes from it.
            Checkpoint::load(&latest).unwrap_or_else(|e| panic!("kill {k} after {delay:?}: {e}"));
            resume(&out, "2")
        } else {
            // Killed before its first checkpoint: a plain restart, over the dead run's lock.
            spawn_train(&out, &cfg, "2").wait_with_output().unwrap()
        };
        assert!(
            o.status.success(),
            "kill {k} after {delay:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            fingerprint(&latest) == want,
            "kill {k} after {delay:?}: the final checkpoint differs from the uninterrupted run's"
        );
        assert_eq!(
            metrics_without_timing(&out),
            want_metrics,
            "kill {k}: metrics after the resume"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
