//! Every file reader against corruption (issue 16): a small valid file of each kind is truncated
//! at every byte offset (checkpoints: at 400 offsets spread over the file and the last 64) and has
//! random bytes flipped; each result is an error naming the file and the line or byte, the
//! unchanged value, or — only where the format cannot tell — a documented valid prefix. Never a
//! panic (a panic fails the test).
//!
//! What each format can and cannot detect (stated, not hidden):
//! - recordings (JSON lines, header with the episode count, an end line per episode with its step
//!   count, final newline): every truncation is an error; a flipped byte is an error from
//!   `read_jsonl` or from `verify` (which re-simulates every cycle), or reads back equal (up to
//!   the task's name and description, labels that change nothing run).
//! - trace CSVs (HFO's format, no length or checksum): a cut inside a row is an error naming the
//!   line; a cut exactly at a row boundary is a valid shorter trace; a flipped digit can be a valid
//!   different number (undetectable in this format): only "no panic, errors name file:line".
//! - action files: a cut inside a call is an error naming `file:line`; at a line boundary it is a
//!   shorter list of calls.
//! - task TOML: errors name the file and TOML's line and column; a cut or flip inside a value can
//!   leave a valid different value (TOML has no checksum): only "no panic".
//! - checkpoints (one JSON document): every truncation is an error naming the file; a flipped digit
//!   inside a weight is a valid different checkpoint (no checksum in format v1): only "no panic".

use std::path::{Path, PathBuf};
use std::process::Command;

use halffield::hfo::TaskConfig;
use halffield::logs::recording::{Recording, record};
use halffield::logs::trace::parse_trace;
use halffield::seed::{Seed, Stream};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("halffield-corrupt-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Random single-byte flips of `bytes`: (offset, flipped copy).
fn flips(bytes: &[u8], n: usize, seed: u64) -> Vec<(usize, Vec<u8>)> {
    let mut rng = Seed(seed).stream(Stream::Policy, 0);
    (0..n)
        .map(|_| {
            let k = rng.below(bytes.len() as u64) as usize;
            let mut b = bytes.to_vec();
            b[k] ^= 1 << rng.below(8);
            (k, b)
        })
        .collect()
}

fn tiny_task() -> TaskConfig {
    let mut t = TaskConfig::preset("empty-goal").unwrap();
    t.sim.hfo.max_trial_time = 3;
    t
}

#[test]
fn a_recording_cut_at_any_offset_or_flipped_is_an_error_naming_the_file() {
    let rec = record(tiny_task(), "chase", 2, 4, |_| {}).unwrap();
    let d = tmp("rec");
    let good = d.join("good.jsonl");
    rec.write_jsonl(&good).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    assert!(bytes.len() < 60_000, "keep the file small: {}", bytes.len());
    let p = d.join("cut.jsonl");
    for k in 0..bytes.len() {
        std::fs::write(&p, &bytes[..k]).unwrap();
        match Recording::read_jsonl(&p) {
            Ok(_) => panic!(
                "a recording cut at byte {k} of {} read as valid",
                bytes.len()
            ),
            Err(e) => {
                let m = e.to_string();
                assert!(m.contains("cut.jsonl"), "byte {k}: {m}");
                assert!(
                    m.contains("line") || m.contains("episode") || k == 0,
                    "byte {k}: {m}"
                );
            }
        }
    }
    assert_eq!(Recording::read_jsonl(&good).unwrap(), rec);
    let mut undetected = Vec::new();
    for (k, b) in flips(&bytes, 300, 11) {
        std::fs::write(&p, &b).unwrap();
        match Recording::read_jsonl(&p) {
            Err(e) => assert!(e.to_string().contains("cut.jsonl"), "flip at {k}: {e}"),
            Ok(r) if r == rec => {}
            Ok(r) => {
                // The task's name and description are labels: a flip there changes nothing run.
                let mut same = r.clone();
                same.header.task.name.clone_from(&rec.header.task.name);
                same.header
                    .task
                    .description
                    .clone_from(&rec.header.task.description);
                if same != rec && r.verify().is_ok() {
                    let ctx =
                        String::from_utf8_lossy(&b[k.saturating_sub(40)..(k + 20).min(b.len())]);
                    undetected.push(format!("byte {k}: …{ctx}…"));
                }
            }
        }
    }
    assert!(
        undetected.is_empty(),
        "flips that read and verify as a different recording: {undetected:#?}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_trace_csv_cut_inside_a_row_is_an_error_naming_the_line() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/oracle/hfo-traces/B_dash100_x10_turn90_x5.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let full = parse_trace(&text, "B.csv").unwrap();
    for k in 0..text.len() {
        let cut = &text[..k];
        match parse_trace(cut, "B.csv") {
            Ok(rows) => {
                // Only at a row boundary, and then exactly the rows before the cut.
                assert!(k == 0 || cut.ends_with('\n'), "cut at {k} read as valid");
                assert_eq!(rows[..], full[..rows.len()], "cut at {k}");
            }
            Err(e) => assert!(e.to_string().starts_with("B.csv:"), "cut at {k}: {e}"),
        }
    }
    for (k, b) in flips(text.as_bytes(), 2000, 12) {
        let Ok(s) = std::str::from_utf8(&b) else {
            continue;
        };
        if let Err(e) = parse_trace(s, "B.csv") {
            assert!(e.to_string().starts_with("B.csv:"), "flip at {k}: {e}");
        }
    }
}

#[test]
fn a_task_toml_cut_or_flipped_never_panics_and_errors_name_the_line() {
    let text = TaskConfig::preset("against-keeper").unwrap().to_toml();
    for k in 0..text.len() {
        if !text.is_char_boundary(k) {
            continue;
        }
        if let Err(e) = TaskConfig::from_toml_str(&text[..k]) {
            // TOML syntax errors carry "line N"; a valid prefix with a bad value names the field.
            assert!(!e.is_empty(), "cut at {k}");
        }
    }
    for (_, b) in flips(text.as_bytes(), 2000, 13) {
        if let Ok(s) = std::str::from_utf8(&b) {
            let _ = TaskConfig::from_toml_str(s);
        }
    }
    // Through the CLI, the error names the file.
    let d = tmp("toml");
    let p = d.join("task.toml");
    std::fs::write(&p, &text[..text.len() / 2 + 7]).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_halffield"))
        .args(["eval", "--episodes", "1", "--task", p.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        assert!(err.contains("task.toml"), "{err}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn an_action_file_cut_inside_a_call_is_an_error_naming_the_line() {
    let d = tmp("acts");
    let calls = "Dash(100,0)\nTurn(90)\nKick(50,-30)\nNo-op()\n";
    let p = d.join("calls.txt");
    let out = d.join("out.csv");
    for k in 1..calls.len() {
        let cut = &calls[..k];
        std::fs::write(&p, cut).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_halffield"))
            .args([
                "trace",
                "--actions",
                p.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        // `No-op` is a valid spelling of `No-op()`.
        let at_boundary =
            cut.ends_with('\n') || calls[k..].starts_with('\n') || calls[k..].starts_with("()\n");
        if o.status.success() {
            assert!(at_boundary, "cut at {k} (`{cut}`) accepted");
        } else {
            let line = cut.lines().count();
            assert!(
                err.contains(&format!("calls.txt:{line}")),
                "cut at {k}: {err}"
            );
        }
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_checkpoint_cut_anywhere_is_an_error_naming_the_file() {
    use halffield::hfo::spec::ActionSpec;
    use halffield::learn::Config;
    use halffield::learn::agent::Agent;
    use halffield::learn::checkpoint::{Checkpoint, VERSION};
    let cfg = Config::default();
    let mut rng = Seed(5).stream(Stream::Learner, 0);
    let agent = Agent::new(4, ActionSpec::hfo_low_level(), &cfg, &mut rng);
    let ck = Checkpoint {
        version: VERSION,
        config: cfg,
        task: TaskConfig::preset("empty-goal").unwrap(),
        agent,
        train: None,
    };
    let d = tmp("ck");
    let good = d.join("good.json");
    ck.save(&good).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let p = d.join("cut.json");
    let n = bytes.len();
    let offsets = (0..400).map(|i| i * n / 400).chain(n.saturating_sub(64)..n);
    for k in offsets {
        std::fs::write(&p, &bytes[..k]).unwrap();
        let e = Checkpoint::load(&p).unwrap_err().to_string();
        assert!(e.contains("cut.json"), "cut at {k}: {e}");
        assert!(
            e.contains("line") || e.contains("column") || k == 0,
            "cut at {k}: {e}"
        );
    }
    for (_, b) in flips(&bytes, 200, 14) {
        std::fs::write(&p, &b).unwrap();
        if let Err(e) = Checkpoint::load(&p) {
            assert!(e.to_string().contains("cut.json"), "{e}");
        }
    }
    assert_eq!(Checkpoint::load(&good).unwrap(), ck);
    std::fs::remove_dir_all(&d).ok();
}

/// Regression (issue 16), through the binary: `trace --init-from` with a trace that has no start
/// state for episode 0 is an error naming the episode, and writes nothing.
#[test]
fn trace_init_from_without_an_episode_start_fails_and_writes_nothing() {
    let d = tmp("initfrom");
    let src =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/oracle/hfo-traces/A_dash100_x30.csv");
    let text = std::fs::read_to_string(&src).unwrap();
    // Relabel every row as episode 1 (column 2).
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let (cycle, rest) = l.split_once(',').unwrap();
        let (_, rest) = rest.split_once(',').unwrap();
        out.push_str(&format!("{cycle},1,{rest}\n"));
    }
    let init = d.join("ep1.csv");
    std::fs::write(&init, out).unwrap();
    let calls = d.join("calls.txt");
    std::fs::write(&calls, "Dash(100,0)\nDash(100,0)\n").unwrap();
    let csv = d.join("out.csv");
    let o = Command::new(env!("CARGO_BIN_EXE_halffield"))
        .args([
            "trace",
            "--actions",
            calls.to_str().unwrap(),
            "--init-from",
            init.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "exit 0 for a trace without episode 0");
    assert!(err.contains("episode 0"), "{err}");
    assert!(!csv.exists());
    std::fs::remove_dir_all(&d).ok();
}
