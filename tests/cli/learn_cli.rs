//! `halffield train` and `halffield eval --checkpoint` end to end (small config).
#![cfg(feature = "learn")]

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_halffield"))
}

#[test]
fn train_writes_its_files_and_eval_reads_the_checkpoint() {
    let dir = std::env::temp_dir().join(format!("halffield-learn-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("small.toml");
    std::fs::write(
        &cfg,
        "num_envs = 4\nhorizon = 32\nminibatch = 64\nhidden = [32, 32]\neval_episodes = 3\n\
         eval_greedy = true\nreport_heatmap_episodes = 1\nreport_video_episodes = 1\n",
    )
    .unwrap();
    let out = dir.join("run");
    let o = bin()
        .args([
            "train",
            "--algo",
            "h-ppo",
            "--task",
            "go-to-ball",
            "--steps",
            "512",
        ])
        .args(["--seed", "3", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "config.toml",
        "task.toml",
        "metrics.csv",
        "metrics.jsonl",
        "latest.json",
        "eval.json",
        "eval-greedy.json",
        "report.md",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    // The report lists every file it wrote; the CPU-drawn curve needs only `render`.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for line in report.lines().filter(|l| l.starts_with("| `")) {
        let f = line.split('`').nth(1).unwrap();
        assert!(out.join(f).exists(), "report.md lists missing {f}");
    }
    #[cfg(feature = "render")]
    {
        // (512 steps of go-to-ball may end no episode: then the curve is skipped with a note.)
        assert!(
            out.join("learning_curve.png").exists() || report.contains("learning curve skipped"),
            "{report}"
        );
        // The GPU parts are either there or skipped with *their* note (never a failed training);
        // CI has lavapipe, so there they must be there.
        let skipped = report.contains("heatmap / video of the final policy skipped:");
        assert!(
            out.join("heatmap.png").exists() != skipped,
            "heatmap.png exists exactly when its skip note is absent:\n{report}"
        );
        assert!(
            std::env::var_os("CI").is_none() || !skipped,
            "CI has a (software) GPU adapter: the heatmap must be drawn:\n{report}"
        );
    }
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4, "{csv}");
    let saved = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(
        saved.contains("algo = \"h-ppo\"") && saved.contains("seed = 3"),
        "{saved}"
    );
    let o = bin()
        .args(["eval", "--episodes", "3", "--json", "--checkpoint"])
        .arg(out.join("latest.json"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["episodes"], 3);
    assert_eq!(r["task"], "go-to-ball");
    // `curves` draws runs into one figure; a directory that is not a run is a clear error.
    #[cfg(feature = "render")]
    {
        let o = bin()
            .arg("curves")
            .arg(&out)
            .arg("--out")
            .arg(dir.join("curves.png"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(dir.join("curves.png").exists());
        let o = bin()
            .arg("curves")
            .arg(&dir)
            .arg("--out")
            .arg(dir.join("x.png"))
            .output()
            .unwrap();
        assert!(!o.status.success());
        assert!(String::from_utf8_lossy(&o.stderr).contains("is not a run directory"));
    }
    // Evaluating on another task: only if the observation width matches.
    let o = bin()
        .args([
            "eval",
            "--episodes",
            "2",
            "--task",
            "against-keeper",
            "--checkpoint",
        ])
        .arg(out.join("latest.json"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("does not match task `against-keeper`"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A missing checkpoint is a clear error.
    let o = bin()
        .args(["eval", "--checkpoint"])
        .arg(dir.join("missing.json"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("does not exist"));
}

#[test]
fn help_lists_the_subcommands_and_the_main_job() {
    let o = bin().arg("--help").output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for c in ["train", "eval", "bench", "render", "heatmap"] {
        assert!(text.contains(c), "--help lacks {c}: {text}");
    }
    assert!(text.contains("no subcommand"), "{text}");
}
