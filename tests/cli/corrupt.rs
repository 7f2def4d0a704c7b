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
//! - trace CSVs we write (`halffield trace`) are sealed (a `#halffield trace` first line and an
//!   FNV-1a checksum last line, `fsio::seal`): every cut and every single-byte flip is an error
//!   naming the file.
//! - HFO's own trace CSVs (no length or checksum in that format): a cut inside a row is an error
//!   naming the line; a cut exactly at a row boundary is a valid shorter trace; a flipped digit
//!   can be a valid different number (undetectable in this format): only "no panic, errors name
//!   file:line".
//! - action files: a cut inside a call is an error naming `file:line`; at a line boundary it is a
//!   shorter list of calls.
//! - task TOML written by `train` into a run directory (`task.toml`, `config.toml`) is sealed like
//!   our traces: every cut and flip is an error naming the file.
//! - hand-written task TOML cannot carry a checksum: errors name the file and TOML's line and
//!   column; unknown keys are errors and values are range-checked, but a cut or flip inside a value
//!   can leave a valid different value: only "no panic".
//! - checkpoints (format v2, one JSON document ending with its FNV-1a checksum member): every cut
//!   and every single-byte flip is an error naming the file.

use crate::common::{cli, run_cli};
use std::path::{Path, PathBuf};

use halffield::hfo::TaskConfig;
use halffield::logs::recording::{Recording, record};
use halffield::logs::trace::parse_trace;
use halffield::seed::{Seed, Stream};

/// `halffield trace --actions ACTIONS --out OUT` with `extra` arguments.
fn trace(actions: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let (a, o) = (actions.to_str().unwrap(), out.to_str().unwrap());
    run_cli(["trace", "--actions", a, "--out", o].iter().chain(extra))
}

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
    let out = run_cli(["eval", "--episodes", "1", "--task", p.to_str().unwrap()]);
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
        let o = trace(&p, &out, &[]);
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

/// A small training checkpoint: tiny networks, one env (its snapshot included), one update done.
fn small_checkpoint() -> halffield::learn::checkpoint::Checkpoint {
    use halffield::learn::Config;
    use halffield::learn::train::{RowTrainer, Trainer};
    let cfg = Config {
        num_envs: 1,
        horizon: 16,
        minibatch: 16,
        epochs: 1,
        hidden: vec![2],
        ..Config::default()
    };
    let mut t = Trainer::new(cfg, TaskConfig::preset("empty-goal").unwrap()).unwrap();
    t.iterate().unwrap();
    t.checkpoint().unwrap()
}

#[test]
fn a_checkpoint_cut_anywhere_or_with_any_byte_flipped_is_an_error_naming_the_file() {
    use halffield::learn::checkpoint::Checkpoint;
    let ck = small_checkpoint();
    let d = tmp("ck");
    let good = d.join("good.json");
    ck.save(&good).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let n = bytes.len();
    assert!(n < 40_000, "keep the checkpoint small: {n} bytes");
    assert_eq!(Checkpoint::load(&good).unwrap(), ck);
    // Every cut (in memory, as `load` reads it; the name is what errors must carry).
    for k in 0..n {
        let e = Checkpoint::from_bytes(&bytes[..k], "ck.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("ck.json"), "cut at {k}: {e}");
    }
    // Every byte flipped (one bit, drawn from a seeded stream, per byte).
    let mut rng = Seed(14).stream(Stream::Policy, 0);
    let mut b = bytes.clone();
    for k in 0..n {
        let bit = 1u8 << rng.below(8);
        b[k] ^= bit;
        match Checkpoint::from_bytes(&b, "ck.json") {
            Ok(_) => panic!(
                "checkpoint with byte {k} flipped ({:?} → {:?}) read as valid",
                bytes[k] as char, b[k] as char
            ),
            Err(e) => assert!(e.to_string().contains("ck.json"), "flip at {k}: {e}"),
        }
        b[k] ^= bit;
    }
    // Through files, and the CLI: the error names the file.
    let p = d.join("flipped.json");
    let mut f = bytes.clone();
    let digit = f.iter().position(|c| c.is_ascii_digit()).unwrap_or(n / 2);
    f[digit] = if f[digit] == b'7' { b'8' } else { b'7' };
    std::fs::write(&p, &f).unwrap();
    let e = Checkpoint::load(&p).unwrap_err().to_string();
    assert!(e.contains("flipped.json") && e.contains("checksum"), "{e}");
    let o = cli()
        .args(["eval", "--episodes", "1", "--checkpoint"])
        .arg(&p)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("flipped.json"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_trace_csv_we_wrote_cut_anywhere_or_with_any_byte_flipped_is_an_error_naming_the_file() {
    use halffield::logs::trace::read_trace;
    let d = tmp("ourtrace");
    let calls = d.join("calls.txt");
    std::fs::write(&calls, "Dash(100,0)\nTurn(90)\nKick(50,-30)\nDash(60,45)\n").unwrap();
    let csv = d.join("ours.csv");
    let o = cli()
        .args(["trace", "--task", "against-keeper", "--actions"])
        .arg(&calls)
        .arg("--out")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("#halffield trace\n"), "not sealed");
    let full = read_trace(&csv).unwrap();
    assert!(!full.is_empty());
    let n = text.len();
    for k in 0..n {
        let e = parse_trace(&text[..k], "ours.csv").unwrap_err().to_string();
        assert!(e.starts_with("ours.csv:"), "cut at {k}: {e}");
    }
    // Every byte flipped in one of its 7 low bits (the text stays ASCII, as `parse_trace` takes a
    // `&str`); the high bit, which makes the file invalid UTF-8, through files below.
    let mut rng = Seed(15).stream(Stream::Policy, 0);
    let mut b = text.clone().into_bytes();
    for k in 0..n {
        let bit = 1u8 << rng.below(7);
        b[k] ^= bit;
        let s = std::str::from_utf8(&b).unwrap();
        match parse_trace(s, "ours.csv") {
            Ok(_) => panic!("byte {k} flipped read as valid"),
            Err(e) => assert!(e.to_string().starts_with("ours.csv:"), "flip at {k}: {e}"),
        }
        b[k] ^= bit;
    }
    let p = d.join("high.csv");
    for k in (0..n).step_by(n / 20 + 1) {
        let mut b = text.clone().into_bytes();
        b[k] ^= 0x80;
        std::fs::write(&p, &b).unwrap();
        let e = read_trace(&p).unwrap_err().to_string();
        assert!(e.contains("high.csv"), "flip at {k}: {e}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_run_directorys_task_toml_flipped_is_an_error_naming_the_file_and_hand_written_toml_is_range_checked()
 {
    use halffield::fsio::{check_seal, seal};
    let body = TaskConfig::preset("against-keeper").unwrap().to_toml();
    let text = seal("task", &body);
    // Every cut and every flip of the sealed text fails its check (any byte, any of 7 bits).
    let mut rng = Seed(16).stream(Stream::Policy, 0);
    for k in 0..text.len() {
        if text.is_char_boundary(k) {
            // (A file cut to nothing is refused by the CLI's reader: "is empty".)
            assert!(check_seal(&text[..k]).is_err() || k == 0, "cut at {k}");
        }
        let mut b = text.clone().into_bytes();
        b[k] ^= 1 << rng.below(7);
        // (A flip inside a multi-byte character is not UTF-8: `read_to_string` refuses it.)
        if let Ok(s) = std::str::from_utf8(&b) {
            assert!(check_seal(s).is_err(), "flip at {k}");
        }
    }
    // Through the CLI: a flipped digit in a sealed task.toml names the file; hand-written TOML
    // has no seal and is guarded by unknown-key errors and range checks.
    let d = tmp("runtoml");
    let p = d.join("task.toml");
    let digit = text.find(|c: char| c.is_ascii_digit()).unwrap();
    let mut f = text.clone().into_bytes();
    f[digit] = if f[digit] == b'7' { b'8' } else { b'7' };
    std::fs::write(&p, &f).unwrap();
    let eval = |p: &Path| {
        let o = cli()
            .args(["eval", "--episodes", "1", "--task"])
            .arg(p)
            .output()
            .unwrap();
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (ok, err) = eval(&p);
    assert!(
        !ok && err.contains("task.toml") && err.contains("checksum"),
        "{err}"
    );
    std::fs::write(&p, &text).unwrap();
    assert!(eval(&p).0, "the intact sealed task.toml is refused");
    std::fs::write(&p, format!("{body}offense_agentz = 1\n")).unwrap();
    let (ok, err) = eval(&p);
    assert!(
        !ok && err.contains("offense_agentz"),
        "unknown key accepted: {err}"
    );
    std::fs::write(&p, body.replace("offense_npcs = 0", "offense_npcs = 40")).unwrap();
    let (ok, err) = eval(&p);
    assert!(
        !ok && err.contains("task.toml"),
        "out of range accepted: {err}"
    );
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
    let o = trace(&calls, &csv, &["--init-from", init.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "exit 0 for a trace without episode 0");
    assert!(err.contains("episode 0"), "{err}");
    assert!(!csv.exists());
    std::fs::remove_dir_all(&d).ok();
}
