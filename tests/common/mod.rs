//! Fixtures shared by the test binaries: a known match state, the 11v11 roster, a random
//! low-level action, and (for the trace tests) the search of the log's rounding box for the
//! initial state.
//!
//! The oracle logs round positions to 1e-4, so row `cycle=1` only says the true initial positions
//! lie within ±5e-5 of the printed ones. Kicks and post reflections amplify that rounding, so the
//! contract the trace tests assert is: *some* initial state that the log rounds to row 1 reproduces
//! every following row within tolerance. [`search_rounding_box`] looks for it: the printed values
//! first, then a 5⁴ grid at two resolutions, then a seeded local search whose radius shrinks to
//! 1e-10 m (a run of post bounces needs that precision).

#![allow(dead_code, reason = "each test binary uses part of this module")]

use halffield::hfo::Action;
use halffield::sim::config::StaminaParams;
use halffield::sim::state::{
    BallState, MatchState, PlayMode, PlayerId, PlayerState, RefereeState, Side, Vec2,
    normalize_angle,
};
use halffield::sim::{Roster, Slot, Vec2Ext};

/// Half the log's rounding step, m.
pub const HALF_ROUNDING: f64 = 5e-5;

/// The outcome of one replay: worst error as a fraction of its tolerance (∞ for an exact-match
/// failure such as a referee message), and the failure descriptions.
pub type Outcome = (f64, Vec<String>);

/// Runs `run(offset)` (offset = player dx, dy, ball dx, dy) until an offset gives no failures.
/// Returns that offset, or the best one found with its worst error and failures.
pub fn search_rounding_box(
    mut run: impl FnMut([f64; 4]) -> Outcome,
) -> Result<[f64; 4], ([f64; 4], f64, Vec<String>)> {
    let (w, f) = run([0.0; 4]);
    if f.is_empty() {
        return Ok([0.0; 4]);
    }
    let q = HALF_ROUNDING;
    let mut best = ([0.0; 4], w, f);
    for step in [q / 2.0, q / 8.0] {
        let centre = best.0;
        for k in 0..625usize {
            let d = [k % 5, (k / 5) % 5, (k / 25) % 5, k / 125];
            let o: [f64; 4] =
                std::array::from_fn(|i| (centre[i] + (d[i] as f64 - 2.0) * step).clamp(-q, q));
            let (w, f) = run(o);
            if f.is_empty() {
                return Ok(o);
            }
            if w < best.1 {
                best = (o, w, f);
            }
        }
    }
    let mut rng = halffield::seed::Seed(7).stream(halffield::seed::Stream::Env, 0);
    let mut radius = q / 8.0;
    while radius > 1e-10 {
        let mut improved = false;
        for _ in 0..60 {
            let o: [f64; 4] =
                std::array::from_fn(|i| (best.0[i] + rng.uniform(-radius, radius)).clamp(-q, q));
            let (w, f) = run(o);
            if f.is_empty() {
                return Ok(o);
            }
            if w < best.1 {
                best = (o, w, f);
                improved = true;
            }
        }
        if !improved {
            radius *= 0.5;
        }
    }
    Err(best)
}

/// Angle difference in degrees, wrapped to [0, 180].
pub fn angle_diff_deg(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// A fixed match state: one attacker, the goalie, the ball (the renderer's golden image).
pub fn known_state() -> MatchState {
    let st = StaminaParams::default();
    let mut goalie = PlayerState::new(
        PlayerId {
            side: Side::Right,
            unum: 1,
        },
        true,
        Vec2::new(50.0, 0.0),
        &st,
    );
    goalie.body = std::f64::consts::PI;
    MatchState {
        time: 42,
        play_mode: PlayMode::PlayOn,
        ball: BallState {
            pos: Vec2::new(30.0, 10.0),
            vel: Vec2::ZERO,
        },
        players: vec![
            PlayerState::new(
                PlayerId {
                    side: Side::Left,
                    unum: 7,
                },
                false,
                Vec2::new(20.0, -5.0),
                &st,
            ),
            goalie,
        ],
        referee: RefereeState::default(),
    }
}

/// Full 11v11 teams, unum 1 the goalie on both sides.
pub fn roster_11v11() -> Roster {
    let team = || {
        (1..=11)
            .map(|u| Slot {
                unum: u,
                goalie: u == 1,
            })
            .collect()
    };
    Roster {
        left: team(),
        right: team(),
    }
}

/// A uniformly random low-level action: DASH (power −100..100), TURN or KICK (power 0..100), each
/// direction −180..180.
pub fn random_action(r: &mut halffield::seed::Rng) -> Action {
    halffield::agents::random_low_level(r, -100.0)
}

/// The set flags among a VecEnv step's `terminated` and `truncated` (an env flagged both counts
/// twice).
pub fn end_flags(v: &halffield::hfo::VecEnv) -> usize {
    v.terminated()
        .iter()
        .chain(v.truncated())
        .filter(|f| **f)
        .count()
}

/// A crude ball chaser (turn to the ball, dash, kick/tackle/catch when close), so that kicks,
/// tackles, catches and crowding around the ball actually happen in the rollouts.
pub fn chase_command(
    rng: &mut halffield::seed::Rng,
    st: &MatchState,
    i: usize,
) -> halffield::sim::Command {
    let p = &st.players[i];
    let rel = st.ball.pos - p.pos;
    let bearing = normalize_angle(rel.angle() - p.body);
    let d = rel.length();
    if d < 1.085 {
        return match rng.below(4) {
            0 => halffield::sim::Command::Tackle {
                dir: rng.uniform(-180.0, 180.0),
            },
            1 if p.goalie => halffield::sim::Command::Catch {
                dir: bearing.to_degrees() + 22.62,
            },
            _ => halffield::sim::Command::Kick {
                power: rng.uniform(0.0, 100.0),
                // toward the goal mouth and its posts as often as not
                dir: (normalize_angle(
                    (Vec2::new(52.44, rng.uniform(-8.0, 8.0)) - p.pos).angle() - p.body,
                ))
                .to_degrees(),
            },
        };
    }
    if bearing.abs() > 10f64.to_radians() {
        halffield::sim::Command::Turn {
            moment: bearing.to_degrees() * (1.0 + 5.0 * p.vel.length()),
        }
    } else {
        halffield::sim::Command::Dash {
            power: 100.0,
            dir: 0.0,
        }
    }
}

/// One traced value against the log: raises `worst` to |got − exp| / tol (∞ when that is NaN) and
/// records a failure line `"{at()}: {what} = got, trace exp"` when it exceeds 1.
pub fn check_traced(
    worst: &mut f64,
    failures: &mut Vec<String>,
    at: impl Fn() -> String,
    (what, got, exp, tol): (&str, f64, f64, f64),
) {
    let ratio = (got - exp).abs() / tol;
    *worst = if ratio.is_nan() {
        f64::INFINITY
    } else {
        worst.max(ratio)
    };
    if ratio.is_nan() || ratio > 1.0 {
        failures.push(format!("{}: {what} = {got:.6}, trace {exp:.6}", at()));
    }
}

/// The `halffield` binary of this build, as a command to add arguments to.
pub fn cli() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_halffield"))
}

/// Runs the `halffield` binary with `args` to completion (status, stdout, stderr).
pub fn run_cli<S: AsRef<std::ffi::OsStr>>(
    args: impl IntoIterator<Item = S>,
) -> std::process::Output {
    cli().args(args).output().unwrap()
}

/// Asserts that a command succeeded (its stderr in the message).
pub fn assert_success(o: &std::process::Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The files every trainer writes into its run directory.
pub const RUN_FILES: [&str; 5] = [
    "config.toml",
    "task.toml",
    "metrics.csv",
    "metrics.jsonl",
    "latest.json",
];

/// Asserts that `dir` holds every file of `files` (`what` names the run in the message).
pub fn assert_files(dir: &std::path::Path, files: &[&str], what: &str) {
    for f in files {
        assert!(dir.join(f).exists(), "{what}: missing {f}");
    }
}

/// `halffield train ARGS --config DIR/cfg.toml --out DIR/run` with `config` as the file's text:
/// asserts that it succeeded and wrote [`RUN_FILES`], and returns the run directory.
pub fn train_cli(dir: &std::path::Path, config: &str, args: &[&str]) -> std::path::PathBuf {
    let (cfg, out) = (dir.join("cfg.toml"), dir.join("run"));
    std::fs::write(&cfg, config).unwrap();
    let o = cli()
        .arg("train")
        .args(args)
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_success(&o);
    assert_files(&out, &RUN_FILES, &args.join(" "));
    out
}

/// `halffield eval --checkpoint CK --episodes N --json` (greedy or not): the printed report.
pub fn eval_checkpoint_json(
    ck: &std::path::Path,
    episodes: u64,
    greedy: bool,
) -> serde_json::Value {
    let mut cmd = cli();
    cmd.args(["eval", "--json", "--episodes", &episodes.to_string()]);
    if greedy {
        cmd.arg("--greedy");
    }
    let o = cmd.arg("--checkpoint").arg(ck).output().unwrap();
    assert_success(&o);
    serde_json::from_slice(&o.stdout).unwrap()
}
