//! Feature conformance against the real HFO (b8b2a1d, rcssserver 15.2.2, librcsc 4.1.0).
//!
//! `tests/oracle/hfo-features/` (copied from `shared/oracle/hfo-features/`, provenance in its README)
//! holds `getState()` step by step for a 1v0 run, joined with the server's true state of the same
//! cycle from the game log. For every row with a state (step ≥ 1) we rebuild the state (agent l11,
//! no other players), compute the features and compare **every index** with the recorded value.
//! Step 0 (no true state: the pre-placement world) is compared with the step-0 helpers.
//!
//! Tolerance: the .rcg rounds positions and velocities to 1e−4 and the body angle to 1e−3°, so each
//! index gets the worst-case effect of that rounding, measured on our own function by moving every
//! logged coordinate by half a rounding step (first-order bound, summed over coordinates), plus
//! 2e−6 for HFO's single-precision arithmetic. That is ≈3e−4 for the self-speed feature and far
//! tighter for positions. The only values not compared are velocity directions (low 2/3, 56/57)
//! whose logged speed is under 0.05 m/cycle, where the log cannot define the direction (README).
//! Set `HALFFIELD_ORACLE_REPORT=1` to print the error statistics.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use halffield::hfo::features::{FeatureSet, extract, feature_count, kickable, step0_first_offense};
use halffield::logs::trace::split_csv_line;
use halffield::sim::SimConfig;
use halffield::sim::state::{
    BallState, MatchState, PlayMode, PlayerId, PlayerState, RefereeState, Side, Vec2,
    normalize_angle,
};

/// Half of the .rcg's rounding step for positions and velocities, m or m/cycle.
const POS_HALF_STEP: f64 = 5e-5;
/// Half of the logged body angle's rounding step, degrees.
const BODY_HALF_STEP_DEG: f64 = 5e-4;
/// HFO computes in `float`: slack on top of the rounding bound.
const FLOAT_SLACK: f64 = 2e-6;
/// Velocity directions are undefined in the log below this speed (README).
const MIN_DIRECTION_SPEED: f64 = 0.05;

fn oracle_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/oracle/hfo-features")
}

/// The logged true state of a row.
#[derive(Clone, Copy, Debug)]
struct Logged {
    self_pos: Vec2,
    self_vel: Vec2,
    self_body_deg: f64,
    stamina: f64,
    ball_pos: Vec2,
    ball_vel: Vec2,
    flags: u32,
}

#[derive(Debug)]
struct Row {
    step: u64,
    action: String,
    state: Option<Logged>,
    features: Vec<f64>,
}

fn read_rows(name: &str) -> Vec<Row> {
    let text = std::fs::read_to_string(oracle_dir().join(name)).expect("oracle file");
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = split_csv_line(lines.next().expect("header"));
    let col: HashMap<&str, usize> = header
        .iter()
        .enumerate()
        .map(|(i, c)| (c.as_str(), i))
        .collect();
    let n_features = header
        .iter()
        .filter(|c| {
            c.strip_prefix('f')
                .is_some_and(|n| n.parse::<u32>().is_ok())
        })
        .count();
    lines
        .map(|line| {
            let f = split_csv_line(line);
            let get = |c: &str| f[col[c]].trim().to_string();
            let num = |c: &str| get(c).parse::<f64>().ok();
            let state = num("self_x").map(|sx| Logged {
                self_pos: Vec2::new(sx, num("self_y").unwrap()),
                self_vel: Vec2::new(num("self_vx").unwrap(), num("self_vy").unwrap()),
                self_body_deg: num("self_body").unwrap(),
                stamina: num("self_stamina").unwrap(),
                ball_pos: Vec2::new(num("ball_x").unwrap(), num("ball_y").unwrap()),
                ball_vel: Vec2::new(num("ball_vx").unwrap(), num("ball_vy").unwrap()),
                flags: get("self_state_flags").parse().unwrap(),
            });
            Row {
                step: get("step").parse().unwrap(),
                action: get("action"),
                state,
                features: (0..n_features)
                    .map(|i| get(&format!("f{i}")).parse::<f64>().unwrap())
                    .collect(),
            }
        })
        .collect()
}

/// The match state of a logged row: agent l11 alone with the ball.
fn state_of(l: &Logged, cfg: &SimConfig) -> MatchState {
    let id = PlayerId {
        side: Side::Left,
        unum: 11,
    };
    let mut p = PlayerState::new(id, false, l.self_pos, &cfg.stamina);
    p.vel = l.self_vel;
    p.body = normalize_angle(l.self_body_deg.to_radians());
    p.stamina = l.stamina;
    p.flags.kicked = l.flags & 0x2 != 0;
    p.flags.ball_collision = l.flags & 0x400 != 0;
    p.flags.player_collision = l.flags & 0x800 != 0;
    p.flags.post_collision = l.flags & 0x1_0000 != 0;
    MatchState {
        time: 0,
        play_mode: PlayMode::PlayOn,
        ball: BallState {
            pos: l.ball_pos,
            vel: l.ball_vel,
        },
        players: vec![p],
        referee: RefereeState::default(),
    }
}

/// HFO's last-action status after the previous row's action (§3.4/§5.6): Dash/Turn succeed unless
/// frozen (never here), NOOP fails, Kick succeeds iff the ball was kickable in the previous state.
fn last_action_ok(prev: &Row, cfg: &SimConfig) -> bool {
    match prev.action.as_str() {
        "Dash" | "Turn" => true,
        "No-op" => false,
        "Kick" => prev.state.is_some_and(|l| {
            let s = state_of(&l, cfg);
            kickable(&s.players[0], &s.ball, cfg)
        }),
        other => panic!("unexpected action {other}"),
    }
}

fn compute(set: FeatureSet, l: &Logged, cfg: &SimConfig, ok: bool, out: &mut Vec<f32>) {
    let s = state_of(l, cfg);
    extract(set, &s, cfg, 0, ok, out);
}

/// Per-index worst-case effect of the log's rounding on our own function, plus [`FLOAT_SLACK`]:
/// each logged vector (self position, self velocity, ball position, ball velocity) is moved to the
/// corners and edge midpoints of its rounding box and the body angle by half its step; the largest
/// change of each vector is summed over the vectors (first-order bound).
fn tolerances(set: FeatureSet, l: &Logged, cfg: &SimConfig, ok: bool) -> Vec<f64> {
    const MOVES: [(f64, f64); 8] = [
        (1.0, 1.0),
        (1.0, -1.0),
        (-1.0, 1.0),
        (-1.0, -1.0),
        (1.0, 0.0),
        (-1.0, 0.0),
        (0.0, 1.0),
        (0.0, -1.0),
    ];
    let mut base = Vec::new();
    compute(set, l, cfg, ok, &mut base);
    let mut tol = vec![FLOAT_SLACK; base.len()];
    let mut moved = Vec::new();
    let mut worst = vec![0.0f64; base.len()];
    for object in 0..5 {
        worst.iter_mut().for_each(|w| *w = 0.0);
        let moves: &[(f64, f64)] = if object < 4 { &MOVES } else { &MOVES[4..6] };
        for &(sx, sy) in moves {
            let mut m = *l;
            let d = Vec2::new(sx * POS_HALF_STEP, sy * POS_HALF_STEP);
            match object {
                0 => m.self_pos += d,
                1 => m.self_vel += d,
                2 => m.ball_pos += d,
                3 => m.ball_vel += d,
                _ => m.self_body_deg += sx * BODY_HALF_STEP_DEG,
            }
            compute(set, &m, cfg, ok, &mut moved);
            for i in 0..base.len() {
                worst[i] = worst[i].max((f64::from(moved[i]) - f64::from(base[i])).abs());
            }
        }
        for i in 0..base.len() {
            tol[i] += worst[i];
        }
    }
    tol
}

/// Velocity-direction indices of the 1v0 sets and the speed that defines them.
fn direction_speed(set: FeatureSet, i: usize, l: &Logged) -> Option<f64> {
    match (set, i) {
        (FeatureSet::Low, 2 | 3) => Some(l.self_vel.length()),
        (FeatureSet::Low, 56 | 57) => Some(l.ball_vel.length()),
        _ => None,
    }
}

struct Summary {
    rows: usize,
    compared: usize,
    skipped: usize,
    worst_ratio: f64,
    worst_abs: f64,
    /// Largest error at step 0.
    step0_worst: f64,
    /// (error, step, index, tolerance) of the largest absolute error.
    worst_at: (f64, usize, usize, f64),
    /// (error, step, index, tolerance) of the largest error relative to its tolerance.
    worst_ratio_at: (f64, usize, usize, f64),
}

fn check(name: &str, set: FeatureSet) -> Summary {
    let cfg = SimConfig::deterministic();
    let rows = read_rows(name);
    let n = feature_count(set, 0, 0);
    assert_eq!(rows.len(), 100, "{name}: steps");
    let mut failures = Vec::new();
    let mut sum = Summary {
        rows: 0,
        compared: 0,
        skipped: 0,
        worst_ratio: 0.0,
        worst_abs: 0.0,
        step0_worst: 0.0,
        worst_at: (0.0, 0, 0, 0.0),
        worst_ratio_at: (0.0, 0, 0, 0.0),
    };
    let mut out = Vec::new();
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.step, k as u64, "{name}: rows in step order");
        assert_eq!(row.features.len(), n, "{name} step {k}: feature count");
        sum.rows += 1;
        let Some(l) = row.state else {
            // Step 0: the pre-placement world, compared within 1e-6.
            assert_eq!(k, 0, "{name}: only step 0 lacks a state");
            step0_first_offense(set, &cfg, 0, 0, &mut out);
            for (i, (&got, &want)) in out.iter().zip(&row.features).enumerate() {
                let err = (f64::from(got) - want).abs();
                sum.compared += 1;
                sum.step0_worst = sum.step0_worst.max(err);
                if err > 1e-6 {
                    failures.push(format!("step 0 f{i}: got {got}, HFO {want}"));
                }
            }
            continue;
        };
        let ok = last_action_ok(&rows[k - 1], &cfg);
        compute(set, &l, &cfg, ok, &mut out);
        assert_eq!(out.len(), n);
        let tol = tolerances(set, &l, &cfg, ok);
        for i in 0..n {
            if direction_speed(set, i, &l).is_some_and(|s| s < MIN_DIRECTION_SPEED) {
                sum.skipped += 1;
                continue;
            }
            let got = f64::from(out[i]);
            let want = row.features[i];
            let err = (got - want).abs();
            sum.compared += 1;
            sum.worst_abs = sum.worst_abs.max(err);
            if err / tol[i] > sum.worst_ratio {
                sum.worst_ratio = err / tol[i];
                sum.worst_ratio_at = (err, k, i, tol[i]);
            }
            if err > sum.worst_at.0 {
                sum.worst_at = (err, k, i, tol[i]);
            }
            if err > tol[i] {
                failures.push(format!(
                    "step {k} f{i}: got {got:.9}, HFO {want:.9}, error {err:.2e} > tolerance {:.2e}",
                    tol[i]
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{name}: {} mismatches:\n{}",
        failures.len(),
        failures.join("\n")
    );
    if std::env::var_os("HALFFIELD_ORACLE_REPORT").is_some() {
        println!(
            "{name}: {} rows, {} values compared, {} skipped (undefined direction), \
             step 0 worst error {:.1e}; steps 1-99 worst error {:.2e} (step {} f{}, tolerance \
             {:.2e}), worst error/tolerance {:.2} (step {} f{}, error {:.2e})",
            sum.rows,
            sum.compared,
            sum.skipped,
            sum.step0_worst,
            sum.worst_abs,
            sum.worst_at.1,
            sum.worst_at.2,
            sum.worst_at.3,
            sum.worst_ratio,
            sum.worst_ratio_at.1,
            sum.worst_ratio_at.2,
            sum.worst_ratio_at.0
        );
    }
    sum
}

#[test]
fn low_level_matches_hfo_1v0() {
    let s = check("1v0_low.csv", FeatureSet::Low);
    assert_eq!(s.rows, 100);
    assert_eq!(s.compared + s.skipped, 100 * 59);
    // Every index except the two velocity-direction pairs is compared in every row.
    assert!(s.skipped <= 99 * 4);
}

#[test]
fn high_level_matches_hfo_1v0() {
    let s = check("1v0_high.csv", FeatureSet::High);
    assert_eq!(s.rows, 100);
    assert_eq!(s.skipped, 0);
    assert_eq!(s.compared, 100 * 12);
}

/// The tolerance is about the log's rounding, not a fudge: the speed features, the only ones
/// that scale a velocity by a small normaliser, stay near 3e-4, everything positional far below.
#[test]
fn tolerances_are_the_logs_rounding() {
    let cfg = SimConfig::deterministic();
    let rows = read_rows("1v0_low.csv");
    for row in &rows[1..] {
        let l = row.state.unwrap();
        let tol = tolerances(FeatureSet::Low, &l, &cfg, true);
        for (i, &t) in tol.iter().enumerate() {
            if direction_speed(FeatureSet::Low, i, &l).is_some() {
                continue;
            }
            // Index 4 (self speed, /0.46) ≈ 3.1e-4; ball bearings near the ball ≈ 2e-4.
            assert!(t <= 3.2e-4, "step {} f{i}: tolerance {t:.2e}", row.step);
        }
    }
}
