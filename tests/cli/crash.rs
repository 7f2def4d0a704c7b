//! Crash safety of `train` (issue 16), the part done: two runs into one `--out` cannot overwrite
//! each other. A live owner's `train.lock` makes a second `train` refuse with a clear error (and
//! leave the owner's files alone); a lock left by a dead process (SIGKILL) is taken over; the lock
//! is gone after a normal run.
#![cfg(feature = "learn")]

use std::process::Command;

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
