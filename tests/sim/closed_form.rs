//! `shared/spec/physics.md` §17 (closed-form sanity values, type-0 player, noise off) as tests
//! against the real [`Match`] API. Each test is named after the contract it guards; the numbers in
//! the assertions are the spec's, the tolerances are either exact (integer stamina arithmetic),
//! 1e-9 against the closed form, or the spec's printed precision.

use halffield::sim::Vec2Ext;
use std::f64::consts::PI;

use halffield::seed::{Seed, Stream};
use halffield::sim::field::POSTS;
use halffield::sim::{
    Command, Event, Match, PlayerId, RefereeMessage, Roster, Side, SimConfig, Vec2,
};

const AGENT: PlayerId = PlayerId {
    side: Side::Left,
    unum: 11,
};
const GOALIE: PlayerId = PlayerId {
    side: Side::Right,
    unum: 1,
};
/// Somewhere far from everything, inside the HFO half (no out-of-bounds).
const FAR_BALL: Vec2 = Vec2::new(30.0, -30.0);

/// `--deterministic` defaults with the referee's time limits off, so that long closed-form runs
/// are never interrupted by an OUT_OF_TIME reset (which would recover stamina and move everyone).
fn quiet() -> SimConfig {
    let mut cfg = SimConfig::deterministic();
    cfg.hfo.max_untouched_time = 0;
    cfg.hfo.max_trial_time = 0;
    cfg
}

fn new_match(offense: usize, defense: usize, seed: u64) -> Match {
    Match::new(quiet(), &Roster::hfo(offense, defense).unwrap(), Seed(seed)).unwrap()
}

/// 1v0 with the agent at `pos` facing `body` (radians), at rest, and the ball at `ball`, at rest.
fn solo(pos: Vec2, body: f64, ball: Vec2) -> Match {
    let mut m = new_match(1, 0, 1);
    m.place_player(AGENT, pos, Vec2::ZERO, Some(body)).unwrap();
    m.place_ball(ball, Vec2::ZERO).unwrap();
    m
}

fn dash(power: f64, dir: f64) -> Command {
    Command::Dash { power, dir }
}

#[track_caller]
fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:.12}, want {want:.12} (tol {tol:e})"
    );
}

fn angle_deg_diff(a_rad: f64, b_deg: f64) -> f64 {
    let d = (a_rad.to_degrees() - b_deg).rem_euclid(360.0);
    d.min(360.0 - d)
}

fn step1(m: &mut Match, cmd: Command) -> Vec<Event> {
    m.step(&[cmd]).unwrap().events.to_vec()
}

fn rejected(events: &[Event], who: PlayerId) -> Option<&'static str> {
    events.iter().find_map(|e| match e {
        Event::CommandRejected { player, reason } if *player == who => Some(*reason),
        _ => None,
    })
}

// ---------------------------------------------------------------------------------------------
// Dash
// ---------------------------------------------------------------------------------------------

#[test]
fn dash_100_from_rest_displaces_one_minus_point_four_pow_n_and_stores_point_four_of_it() {
    let mut m = solo(Vec2::new(-40.0, 20.0), 0.0, FAR_BALL);
    let mut prev = m.state().players[0].pos;
    for (k, want) in [0.6, 0.84, 0.936, 0.9744, 0.98976].into_iter().enumerate() {
        let n = k as i32 + 1;
        step1(&mut m, dash(100.0, 0.0));
        let p = &m.state().players[0];
        let d = p.pos - prev;
        close(d.x, want, 1e-12, &format!("u_{n}"));
        close(
            d.x,
            1.0 - 0.4f64.powi(n),
            1e-12,
            &format!("u_{n} closed form"),
        );
        assert_eq!(d.y, 0.0);
        close(p.vel.x, 0.4 * want, 1e-12, &format!("v_{n}"));
        assert_eq!(p.vel.y, 0.0);
        prev = p.pos;
    }
    // 95 % of the terminal 1.0 m/cycle is first reached at n = 4.
    let u3: f64 = 1.0 - 0.4f64.powi(3);
    let u4: f64 = 1.0 - 0.4f64.powi(4);
    assert!(u3 < 0.95 && u4 >= 0.95);
}

#[test]
fn dash_100_covers_9_3334_m_in_10_cycles_and_first_passes_10_m_at_cycle_11() {
    let start = Vec2::new(-40.0, 20.0);
    let mut m = solo(start, 0.0, FAR_BALL);
    let mut first_past_10 = None;
    for n in 1..=11 {
        step1(&mut m, dash(100.0, 0.0));
        let dist = m.state().players[0].pos.x - start.x;
        let closed = n as f64 - (0.4 / 0.6) * (1.0 - 0.4f64.powi(n));
        close(dist, closed, 1e-9, &format!("distance after {n}"));
        match n {
            1 => close(dist, 0.6, 1e-12, "d1"),
            2 => close(dist, 1.44, 1e-12, "d2"),
            3 => close(dist, 2.376, 1e-12, "d3"),
            4 => close(dist, 3.3504, 1e-12, "d4"),
            5 => close(dist, 4.34016, 1e-12, "d5"),
            10 => close(dist, 9.3334, 5e-5, "d10"),
            11 => close(dist, 10.3334, 5e-5, "d11"),
            _ => {}
        }
        if dist > 10.0 && first_past_10.is_none() {
            first_past_10 = Some(n);
        }
    }
    assert_eq!(first_past_10, Some(11));
}

/// Runs `cycles` dashes and returns the last per-cycle displacement and the stamina after step 1.
fn terminal_dash(power: f64, dir: f64, cycles: usize) -> (Vec2, f64) {
    let mut m = solo(Vec2::new(-20.0, 20.0), 0.0, FAR_BALL);
    let mut prev = m.state().players[0].pos;
    let mut last = Vec2::ZERO;
    let mut stamina1 = 0.0;
    for k in 0..cycles {
        step1(&mut m, dash(power, dir));
        let p = &m.state().players[0];
        last = p.pos - prev;
        prev = p.pos;
        if k == 0 {
            stamina1 = p.stamina;
        }
    }
    (last, stamina1)
}

#[test]
fn terminal_dash_displacement_depends_on_dash_direction() {
    for (dir, rate) in [
        (0.0, 1.0),
        (45.0, 0.7),
        (90.0, 0.4),
        (135.0, 0.5),
        (180.0, 0.6),
        (-45.0, 0.7),
        (-90.0, 0.4),
        (-135.0, 0.5),
        (-180.0, 0.6),
    ] {
        let (d, stamina1) = terminal_dash(100.0, dir, 40);
        close(d.length(), rate, 1e-9, &format!("terminal speed at {dir}°"));
        assert!(
            angle_deg_diff(d.angle(), dir) < 1e-9,
            "displacement direction {} for a dash at {dir}°",
            d.angle().to_degrees()
        );
        // A forward-power dash costs its power whatever the direction.
        assert_eq!(stamina1, 8000.0 - 100.0 + 45.0, "cost of dash 100 {dir}");
    }
}

#[test]
fn backward_power_dash_moves_1_0_backward_at_double_cost() {
    // 30 cycles: at −155 stamina per cycle the effort would start to drop after 36.
    let (d, stamina1) = terminal_dash(-100.0, 0.0, 30);
    close(d.x, -1.0, 1e-9, "dash -100 terminal");
    close(d.y, 0.0, 1e-12, "dash -100 lateral");
    assert_eq!(stamina1, 8000.0 - 200.0 + 45.0);
    // versus `dash 100 180`: the same heading, rate 0.6, single cost (§6 quirk)
    let (d, stamina1) = terminal_dash(100.0, 180.0, 30);
    close(d.x, -0.6, 1e-9, "dash 100 180 terminal");
    assert_eq!(stamina1, 8000.0 - 100.0 + 45.0);
}

#[test]
fn dash_direction_is_rounded_to_45_degrees_half_to_even() {
    for (sent, used) in [
        (22.5, 0.0),
        (67.5, 90.0),
        (-157.5, -180.0),
        (30.0, 45.0),
        (-10.0, 0.0),
        (400.0, 180.0),
    ] {
        let mut m = solo(Vec2::new(-20.0, 20.0), 0.0, FAR_BALL);
        step1(&mut m, dash(100.0, sent));
        let d = m.state().players[0].pos - Vec2::new(-20.0, 20.0);
        assert!(
            angle_deg_diff(d.angle(), used) < 1e-9,
            "dash at {sent}° went {}°, want {used}°",
            d.angle().to_degrees()
        );
    }
}

#[test]
fn dash_at_effort_min_accelerates_0_36_and_reaches_0_6_per_cycle() {
    let mut m = solo(Vec2::new(-40.0, 20.0), 0.0, FAR_BALL);
    {
        // Between the effort thresholds (2400 < stamina < 4800) effort neither rises nor falls.
        let p = &mut m.state_mut().players[0];
        p.effort = 0.6;
        p.stamina = 4700.0;
    }
    let mut prev = m.state().players[0].pos;
    for n in 1..=30 {
        step1(&mut m, dash(100.0, 0.0));
        let p = &m.state().players[0];
        let d = p.pos.x - prev.x;
        prev = p.pos;
        assert_eq!(p.effort, 0.6, "effort moved at cycle {n}");
        if n == 1 {
            close(d, 0.36, 1e-12, "first displacement at effort 0.6");
        }
        if n == 30 {
            close(d, 0.6, 1e-9, "terminal displacement at effort 0.6");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Turn
// ---------------------------------------------------------------------------------------------

fn turn_result(stored_speed: f64, moment: f64) -> f64 {
    let mut m = solo(Vec2::new(-20.0, 20.0), 0.0, FAR_BALL);
    m.place_player(
        AGENT,
        Vec2::new(-20.0, 20.0),
        Vec2::new(stored_speed, 0.0),
        Some(0.0),
    )
    .unwrap();
    step1(&mut m, Command::Turn { moment });
    m.state().players[0].body
}

#[test]
fn turn_actual_angle_is_moment_over_one_plus_five_times_stored_speed() {
    for (speed, moment, want_deg) in [
        (0.0, 180.0, 180.0),
        (0.4, 180.0, 60.0),
        (0.5, 180.0, 180.0 / 3.5),
        (1.0, 180.0, 30.0),
        (0.0, -90.0, -90.0),
        // HFO Turn(90) at |v| = 0.4 sends 270 → clamped to 180 → 60°.
        (0.4, 270.0, 60.0),
    ] {
        let body = turn_result(speed, moment);
        assert!(
            angle_deg_diff(body, want_deg) < 1e-9,
            "turn {moment} at |v| = {speed}: body {}°, want {want_deg}°",
            body.to_degrees()
        );
    }
    // the spec's printed value for |v| = 0.5
    close(180.0 / 3.5, 51.43, 5e-3, "51.43°");
}

#[test]
fn a_turn_is_used_by_the_dash_of_the_next_cycle() {
    let mut m = solo(Vec2::new(-20.0, 20.0), 0.0, FAR_BALL);
    step1(&mut m, Command::Turn { moment: 90.0 });
    let before = m.state().players[0].pos;
    assert_eq!(before, Vec2::new(-20.0, 20.0), "a turn does not move");
    step1(&mut m, dash(100.0, 0.0));
    let d = m.state().players[0].pos - before;
    close(d.x, 0.0, 1e-12, "dash after turn x");
    close(d.y, 0.6, 1e-12, "dash after turn y");
}

// ---------------------------------------------------------------------------------------------
// Kick
// ---------------------------------------------------------------------------------------------

/// The agent at (0, 20) (x = 0 keeps `ball − player` exact), the ball at `ball_dx` along x.
fn kick_setup(body: f64, ball_dx: f64) -> Match {
    solo(Vec2::new(0.0, 20.0), body, Vec2::new(ball_dx, 20.0))
}

#[test]
fn kick_100_from_rest_touching_in_front_gives_2_7_then_45_times_one_minus_0_94_pow_n() {
    let x0 = 0.385;
    let mut m = kick_setup(0.0, x0);
    let ev = step1(
        &mut m,
        Command::Kick {
            power: 100.0,
            dir: 0.0,
        },
    );
    assert!(ev.contains(&Event::Kicked { player: AGENT }), "{ev:?}");
    let b = &m.state().ball;
    close(b.pos.x - x0, 2.7, 1e-12, "first ball displacement");
    close(b.pos.y, 20.0, 1e-12, "ball stays on its line");
    close(b.vel.x, 2.538, 1e-12, "stored ball velocity");
    let mut last_x = b.pos.x;
    let mut first_below_01 = None;
    for n in 2..=55 {
        step1(&mut m, Command::NoOp);
        let x = m.state().ball.pos.x;
        let dist = x - x0;
        close(
            dist,
            45.0 * (1.0 - 0.94f64.powi(n)),
            1e-9,
            &format!("ball distance after {n}"),
        );
        let spec = match n {
            10 => Some(20.762),
            // §17 prints 30.226 although 45·(1 − 0.94¹⁸) = 30.22546: hence one unit of slack.
            18 => Some(30.226),
            20 => Some(31.945),
            30 => Some(37.969),
            50 => Some(42.960),
            55 => Some(43.503),
            _ => None,
        };
        if let Some(s) = spec {
            // the spec prints 3 decimals; allow one unit in the last place
            close(dist, s, 1e-3, &format!("spec distance after {n}"));
        }
        if x - last_x < 0.1 && first_below_01.is_none() {
            first_below_01 = Some(n);
        }
        last_x = x;
    }
    assert_eq!(first_below_01, Some(55));
}

#[test]
fn kick_at_the_kickable_edge_gives_2_025_in_front_and_1_35_behind() {
    let cfg = quiet();
    let ka = cfg.kickable_area(&cfg.player_types[0]);
    close(ka, 1.085, 1e-12, "kickable area");
    // in front, at the edge: factor 1 − 0.25·0.7/0.7 = 0.75
    let mut m = kick_setup(0.0, ka);
    step1(
        &mut m,
        Command::Kick {
            power: 100.0,
            dir: 0.0,
        },
    );
    close(m.state().ball.pos.x - ka, 2.025, 1e-12, "edge, in front");
    // directly behind (body faces −x), at the edge, kicked back along +x: factor 0.5
    let mut m = kick_setup(PI, ka);
    step1(
        &mut m,
        Command::Kick {
            power: 100.0,
            dir: 180.0,
        },
    );
    close(m.state().ball.pos.x - ka, 1.35, 1e-12, "edge, behind");
    close(m.state().ball.pos.y, 20.0, 1e-9, "edge, behind, y");
}

#[test]
fn kick_beyond_the_kickable_area_is_rejected() {
    let cfg = quiet();
    let ka = cfg.kickable_area(&cfg.player_types[0]);
    let mut m = kick_setup(0.0, ka + 1e-9);
    let ev = step1(
        &mut m,
        Command::Kick {
            power: 100.0,
            dir: 0.0,
        },
    );
    assert_eq!(rejected(&ev, AGENT), Some("ball not kickable"));
    assert_eq!(m.state().ball.pos, Vec2::new(ka + 1e-9, 20.0));
}

// ---------------------------------------------------------------------------------------------
// Stamina
// ---------------------------------------------------------------------------------------------

#[test]
fn stamina_under_repeated_dash_100_follows_the_closed_form() {
    let mut m = solo(Vec2::new(-50.0, 20.0), 0.0, FAR_BALL);
    for n in 1..=140u32 {
        step1(&mut m, dash(100.0, 0.0));
        let p = &m.state().players[0];
        if n <= 100 {
            assert_eq!(p.stamina, 8000.0 - 55.0 * n as f64, "stamina at N = {n}");
            assert_eq!((p.recovery, p.effort), (1.0, 1.0), "N = {n}");
        }
        match n {
            100 => {
                assert_eq!(p.stamina, 2500.0);
                assert_eq!(p.capacity, 130_600.0 - 4500.0, "capacity after N = 100");
            }
            101 => {
                close(p.stamina, 2444.91, 1e-9, "stamina N=101");
                close(p.recovery, 0.998, 1e-12, "recovery N=101");
                close(p.effort, 0.995, 1e-12, "effort N=101");
            }
            110 => {
                close(p.stamina, 1945.05, 1e-6, "stamina N=110");
                close(p.recovery, 0.980, 1e-9, "recovery N=110");
                close(p.effort, 0.950, 1e-9, "effort N=110");
            }
            140 => {
                close(p.stamina, 226.2, 1e-6, "stamina N=140");
                close(p.recovery, 0.92, 1e-9, "recovery N=140");
                close(p.effort, 0.80, 1e-9, "effort N=140");
            }
            _ => {}
        }
    }
}

#[test]
fn stamina_when_exhausted_is_recovery_times_45_and_effort_reaches_its_minimum() {
    let mut m = solo(Vec2::new(-50.0, 20.0), 0.0, FAR_BALL);
    let mut effort_min_at = None;
    for n in 1..=200u32 {
        step1(&mut m, dash(100.0, 0.0));
        let p = &m.state().players[0];
        if n > 150 {
            close(
                p.stamina,
                p.recovery * 45.0,
                1e-9,
                &format!("stamina N={n}"),
            );
        }
        if p.effort == 0.6 && effort_min_at.is_none() {
            effort_min_at = Some(n);
        }
    }
    let at = effort_min_at.expect("effort reaches 0.6");
    assert!((170..=190).contains(&at), "effort 0.6 first at N = {at}");
}

// ---------------------------------------------------------------------------------------------
// Tackle
// ---------------------------------------------------------------------------------------------

/// Wilson score interval for `k` successes out of `n` at normal quantile `z`.
fn wilson(k: usize, n: usize, z: f64) -> (f64, f64) {
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let d = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / d;
    let h = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
    (c - h, c + h)
}

/// Successes of `attempts` tackles (dir 0) by the agent at (20, 0) facing +x against a resting ball
/// at `rel` in its body frame. Each attempt restores the position and clears the freeze.
fn tackle_successes(rel: Vec2, attempts: usize, seed: u64) -> usize {
    let mut m = new_match(1, 0, seed);
    let at = Vec2::new(20.0, 0.0);
    let mut wins = 0;
    for _ in 0..attempts {
        m.place_player(AGENT, at, Vec2::ZERO, Some(0.0)).unwrap();
        m.state_mut().players[0].tackle_cycles = 0;
        m.place_ball(at + rel, Vec2::ZERO).unwrap();
        let ev = step1(&mut m, Command::Tackle { dir: 0.0 });
        let success = ev
            .iter()
            .find_map(|e| match e {
                Event::Tackled { player, success } if *player == AGENT => Some(*success),
                _ => None,
            })
            .expect("a Tackled event");
        wins += usize::from(success);
    }
    wins
}

#[test]
fn tackle_success_probability_is_one_minus_d_over_2_pow_6() {
    const N: usize = 4000;
    const Z: f64 = 3.29; // 99.9 %
    for (k, (rel, spec)) in [
        (Vec2::new(1.0, 0.0), 0.9844),
        (Vec2::new(1.085, 0.0), 0.9745),
        (Vec2::new(1.5, 0.0), 0.8220),
        (Vec2::new(1.8, 0.0), 0.4686),
        (Vec2::new(0.5, 1.0), 0.7376),
    ]
    .into_iter()
    .enumerate()
    {
        let p = 1.0 - (rel.x / 2.0).powi(6) - (rel.y / 1.25).powi(6);
        close(p, spec, 5e-5, &format!("closed form at {rel:?}"));
        let wins = tackle_successes(rel, N, 100 + k as u64);
        let (lo, hi) = wilson(wins, N, Z);
        assert!(
            lo <= p && p <= hi,
            "ball at {rel:?}: {wins}/{N} successes, Wilson [{lo:.4}, {hi:.4}] misses p = {p:.4}"
        );
    }
    // At d ≥ 2 the failure "probability" is ≥ 1: never a success.
    assert_eq!(tackle_successes(Vec2::new(2.0, 0.0), 500, 7), 0);
    assert_eq!(tackle_successes(Vec2::new(0.001, 1.25), 500, 8), 0);
}

#[test]
fn a_successful_tackle_dead_ahead_pushes_the_ball_2_7() {
    let mut m = new_match(1, 0, 3);
    let at = Vec2::new(20.0, 0.0);
    m.place_player(AGENT, at, Vec2::ZERO, Some(0.0)).unwrap();
    m.place_ball(Vec2::new(21.0, 0.0), Vec2::ZERO).unwrap();
    // p = 0.984: retry (with a fresh freeze) until one succeeds.
    for _ in 0..20 {
        m.state_mut().players[0].tackle_cycles = 0;
        let ev = step1(&mut m, Command::Tackle { dir: 0.0 });
        if ev.contains(&Event::Tackled {
            player: AGENT,
            success: true,
        }) {
            close(m.state().ball.pos.x - 21.0, 2.7, 1e-12, "tackle push");
            return;
        }
    }
    panic!("no successful tackle in 20 tries at p = 0.984");
}

#[test]
fn tackle_with_the_ball_behind_always_fails() {
    for (k, rel) in [
        Vec2::new(-0.5, 0.0),
        Vec2::new(0.0, 0.5),
        Vec2::new(-0.3, -0.2),
    ]
    .into_iter()
    .enumerate()
    {
        assert_eq!(
            tackle_successes(rel, 300, 50 + k as u64),
            0,
            "ball at {rel:?}"
        );
    }
}

/// A tackle at cycle t freezes body commands at t+1 … t+9; t+10 is accepted again. Checked for a
/// failed (ball behind) and a successful tackle.
#[test]
fn tackle_freezes_body_commands_for_cycles_t_plus_1_to_t_plus_9() {
    for rel in [Vec2::new(-0.5, 0.0), Vec2::new(0.6, 0.0)] {
        let at = Vec2::new(20.0, 0.0);
        let mut m = new_match(1, 0, 11);
        m.place_player(AGENT, at, Vec2::ZERO, Some(0.0)).unwrap();
        m.place_ball(at + rel, Vec2::ZERO).unwrap();
        let t = m.state().time;
        let ev = step1(&mut m, Command::Tackle { dir: 0.0 });
        assert!(ev.iter().any(|e| matches!(e, Event::Tackled { .. })));
        assert!(m.state().players[0].flags.tackled);
        // park the ball so that it cannot collide with the player while we watch
        m.place_ball(FAR_BALL, Vec2::ZERO).unwrap();
        for k in 1..=9 {
            assert_eq!(m.state().time, t + k);
            let pos = m.state().players[0].pos;
            let ev = step1(&mut m, dash(100.0, 0.0));
            assert_eq!(
                rejected(&ev, AGENT),
                Some("frozen by a tackle"),
                "cycle t+{k} ({rel:?})"
            );
            assert_eq!(m.state().players[0].pos, pos, "moved while frozen at t+{k}");
        }
        let stamina = m.state().players[0].stamina;
        let pos = m.state().players[0].pos;
        let ev = step1(&mut m, dash(100.0, 0.0));
        assert_eq!(
            rejected(&ev, AGENT),
            None,
            "t+10 must be accepted ({rel:?})"
        );
        close(
            m.state().players[0].pos.x - pos.x,
            0.6,
            1e-12,
            "dash at t+10",
        );
        assert!(m.state().players[0].stamina <= stamina);
    }
}

// ---------------------------------------------------------------------------------------------
// Goalie catch
// ---------------------------------------------------------------------------------------------

/// 1v1: the agent parked far away, the goalie at (40, 0) facing +x, the ball at `ball` with `vel`.
fn catch_setup(ball: Vec2, vel: Vec2) -> (Match, usize) {
    let mut m = new_match(1, 1, 5);
    m.place_player(AGENT, Vec2::new(5.0, -25.0), Vec2::ZERO, Some(0.0))
        .unwrap();
    m.place_player(GOALIE, Vec2::new(40.0, 0.0), Vec2::ZERO, Some(0.0))
        .unwrap();
    m.place_ball(ball, vel).unwrap();
    let g = m.player_index(GOALIE).unwrap();
    (m, g)
}

fn catch_cmds(g: usize, dir: f64) -> Vec<Command> {
    let mut c = vec![Command::NoOp; g + 1];
    c[g] = Command::Catch { dir };
    c
}

fn caught(events: &[Event]) -> Option<bool> {
    events.iter().find_map(|e| match e {
        Event::Caught { player, success } if *player == GOALIE => Some(*success),
        _ => None,
    })
}

#[test]
fn goalie_catch_inside_the_1_2_by_1_0_rectangle_succeeds_and_outside_fails() {
    // (q.x, q.y) in the catch frame (body 0 + catch dir 0 = +x), both inclusive edges.
    let inside = [
        (0.6, 0.0),
        (1.19, 0.49),
        (1.19, -0.49),
        (0.0, 0.3),
        (0.05, -0.49),
    ];
    let outside = [
        (1.21, 0.0),
        (0.6, 0.51),
        (0.6, -0.51),
        (-0.01, 0.0),
        (1.0, 0.7),
    ];
    for (q, want) in inside
        .iter()
        .map(|q| (q, true))
        .chain(outside.iter().map(|q| (q, false)))
    {
        let (mut m, g) = catch_setup(Vec2::new(40.0 + q.0, q.1), Vec2::ZERO);
        let ev = m.step(&catch_cmds(g, 0.0)).unwrap().events.to_vec();
        assert_eq!(caught(&ev), Some(want), "ball at q = {q:?}: {ev:?}");
    }
    // The catch direction rotates the rectangle: a ball at 90° is caught with dir 90 only.
    let (mut m, g) = catch_setup(Vec2::new(40.0, 1.0), Vec2::ZERO);
    let ev = m.step(&catch_cmds(g, 0.0)).unwrap().events.to_vec();
    assert_eq!(caught(&ev), Some(false));
    let (mut m, g) = catch_setup(Vec2::new(40.0, 1.0), Vec2::ZERO);
    let ev = m.step(&catch_cmds(g, 90.0)).unwrap().events.to_vec();
    assert_eq!(caught(&ev), Some(true));
    // HFO's Catch() aims at bearing + 22.62°, putting the ball on the diagonal: reach 1.3.
    let diag = Vec2::polar(1.299, -(0.5f64.atan2(1.2)));
    let (mut m, g) = catch_setup(Vec2::new(40.0, 0.0) + diag, Vec2::ZERO);
    let bearing = diag.angle().to_degrees();
    let ev = m
        .step(&catch_cmds(g, bearing + 22.62))
        .unwrap()
        .events
        .to_vec();
    assert_eq!(caught(&ev), Some(true), "diagonal catch at 1.299");
}

#[test]
fn successful_catch_teleports_the_goalie_beside_the_ball_which_keeps_its_velocity() {
    let ball0 = Vec2::new(41.0, 0.2);
    let bvel = Vec2::new(0.5, 0.0);
    let (mut m, g) = catch_setup(ball0, bvel);
    let report = m.step(&catch_cmds(g, 0.0)).unwrap();
    let ev = report.events.to_vec();
    let msg = report.referee_message();
    assert_eq!(caught(&ev), Some(true));
    let st = m.state();
    let gp = &st.players[g];
    let rel = ball0 - Vec2::new(40.0, 0.0);
    let want = ball0 - rel * (0.385 / rel.length());
    close(gp.pos.x, want.x, 1e-12, "goalie x");
    close(gp.pos.y, want.y, 1e-12, "goalie y");
    assert_eq!(gp.vel, Vec2::ZERO);
    close(gp.body, rel.angle(), 1e-12, "goalie faces the ball");
    assert!(gp.flags.caught);
    // HFO: no pinning, the ball flies on; the goalie within 1.085 captures at once.
    close(st.ball.pos.x, ball0.x + 0.5, 1e-12, "ball moves on");
    close(st.ball.vel.x, 0.5 * 0.94, 1e-12, "ball keeps its velocity");
    assert_eq!(msg, Some(RefereeMessage::CapturedByDefense { unum: 1 }));
}

#[test]
fn goalie_catch_is_banned_for_5_cycles_after_any_attempt() {
    // A legal attempt that misses (ball far behind), so the referee never ends the trial.
    let (mut m, g) = catch_setup(Vec2::new(35.0, 0.0), Vec2::ZERO);
    let ev = m.step(&catch_cmds(g, 0.0)).unwrap().events.to_vec();
    assert_eq!(caught(&ev), Some(false));
    for k in 1..=4 {
        let ev = m.step(&catch_cmds(g, 0.0)).unwrap().events.to_vec();
        assert_eq!(caught(&ev), None, "t+{k}");
        assert_eq!(rejected(&ev, GOALIE), Some("catch banned"), "t+{k}");
    }
    let ev = m.step(&catch_cmds(g, 0.0)).unwrap().events.to_vec();
    assert_eq!(rejected(&ev, GOALIE), None, "t+5 is legal");
    assert_eq!(caught(&ev), Some(false));
    // After a success the ban is the same.
    let (mut m, g) = catch_setup(Vec2::new(40.6, 0.0), Vec2::ZERO);
    let ev = m.step(&catch_cmds(g, 0.0)).unwrap().events.to_vec();
    assert_eq!(caught(&ev), Some(true));
    assert_eq!(m.state().players[g].catch_ban, 4);
}

#[test]
fn a_field_player_cannot_catch() {
    let mut m = solo(Vec2::new(20.0, 0.0), 0.0, Vec2::new(20.5, 0.0));
    let ev = step1(&mut m, Command::Catch { dir: 0.0 });
    assert_eq!(rejected(&ev, AGENT), Some("catch by a field player"));
}

// ---------------------------------------------------------------------------------------------
// Posts and collisions
// ---------------------------------------------------------------------------------------------

fn min_post_clearance(p: Vec2) -> f64 {
    POSTS
        .iter()
        .map(|c| p.distance(*c))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn ball_shot_head_on_at_a_post_reflects_elastically() {
    // Along +y into the post at (52.44, 7.07): hit at y = 7.07 − 0.145, the rest reflected.
    let mut m = solo(Vec2::new(10.0, -20.0), 0.0, Vec2::new(52.44, 6.0));
    m.place_ball(Vec2::new(52.44, 6.0), Vec2::new(0.0, 2.0))
        .unwrap();
    step1(&mut m, Command::NoOp);
    let b = &m.state().ball;
    let hit = 7.07 - 0.145;
    close(b.pos.y, hit - (2.0 - (hit - 6.0)), 1e-9, "reflected y");
    close(b.pos.x, 52.44, 1e-12, "x unchanged");
    close(b.vel.y, -2.0 * 0.94, 1e-12, "velocity reversed, speed kept");
    close(b.vel.x, 0.0, 1e-12, "no tangential velocity");
    // Along +x into the same post.
    let mut m = solo(Vec2::new(10.0, -20.0), 0.0, FAR_BALL);
    m.place_ball(Vec2::new(50.0, 7.07), Vec2::new(2.5, 0.0))
        .unwrap();
    step1(&mut m, Command::NoOp);
    let b = &m.state().ball;
    close(b.pos.x, 52.295 - (2.5 - 2.295), 1e-9, "reflected x");
    close(b.vel.x, -2.5 * 0.94, 1e-12, "reversed");
}

#[test]
fn ball_shot_obliquely_at_a_post_mirrors_about_the_tangent_with_unchanged_speed() {
    let c = POSTS[1]; // (52.44, 7.07)
    let r = 0.145;
    let start = Vec2::new(51.0, 6.5);
    let v = Vec2::new(2.0, 0.7);
    // First intersection of start + t·v with the circle |x − c| = r.
    let f = start - c;
    let (a, b, cc) = (
        v.length_squared(),
        2.0 * f.dot(v),
        f.length_squared() - r * r,
    );
    let disc = b * b - 4.0 * a * cc;
    assert!(disc > 0.0, "the test shot must hit");
    let t = (-b - disc.sqrt()) / (2.0 * a);
    assert!((0.0..=1.0).contains(&t));
    let h = start + v * t;
    let n = (h - c) * (1.0 / (h - c).length());
    let rest = v * (1.0 - t);
    let refl = rest - n * (2.0 * rest.dot(n));
    let want_pos = h + refl;
    let want_dir = refl * (1.0 / refl.length());

    let mut m = solo(Vec2::new(10.0, -20.0), 0.0, FAR_BALL);
    m.place_ball(start, v).unwrap();
    step1(&mut m, Command::NoOp);
    let got = &m.state().ball;
    close(got.pos.x, want_pos.x, 1e-8, "x");
    close(got.pos.y, want_pos.y, 1e-8, "y");
    close(
        got.vel.length(),
        v.length() * 0.94,
        1e-12,
        "speed kept (then decayed)",
    );
    let gd = got.vel * (1.0 / got.vel.length());
    close(gd.x, want_dir.x, 1e-9, "direction x");
    close(gd.y, want_dir.y, 1e-9, "direction y");
    assert!(got.pos.distance(c) >= r);
}

#[test]
fn player_running_into_a_post_reflects_and_is_flagged() {
    let mut m = solo(Vec2::new(51.44, 7.07), 0.0, FAR_BALL);
    m.place_player(
        AGENT,
        Vec2::new(51.44, 7.07),
        Vec2::new(1.0, 0.0),
        Some(0.0),
    )
    .unwrap();
    step1(&mut m, Command::NoOp);
    let p = &m.state().players[0];
    let hit = 52.44 - 0.36;
    close(p.pos.x, hit - (1.0 - (hit - 51.44)), 1e-9, "reflected x");
    close(p.vel.x, -0.4, 1e-12, "reversed, decayed");
    assert!(p.flags.post_collision);
}

#[test]
fn no_ball_or_player_ever_ends_inside_a_post() {
    let mut rng = Seed(99).stream(Stream::Env, 0);
    let mut m = new_match(1, 0, 99);
    for k in 0..3000 {
        let c = POSTS[rng.below(4) as usize];
        let ball = k % 2 == 0;
        let (reach, vmax) = if ball { (0.145, 3.0) } else { (0.36, 1.1) };
        // a quarter of the starts are already inside the post (pushed there by a collision)
        let r0 = if k % 4 < 1 {
            rng.uniform(0.0, reach)
        } else {
            rng.uniform(reach, 3.0)
        };
        let start = c + Vec2::polar(r0, rng.uniform(-PI, PI));
        let aim = (c - start).angle() + rng.uniform(-0.4, 0.4);
        let vel = Vec2::polar(rng.uniform(0.0, vmax), aim);
        {
            let r = &mut m.state_mut().referee;
            r.over_time = None;
        }
        if ball {
            m.place_player(AGENT, Vec2::new(10.0, -20.0), Vec2::ZERO, None)
                .unwrap();
            m.place_ball(start, vel).unwrap();
        } else {
            m.place_ball(FAR_BALL, Vec2::ZERO).unwrap();
            m.place_player(AGENT, start, vel, None).unwrap();
        }
        step1(&mut m, Command::NoOp);
        let st = m.state();
        let got = if ball { st.ball.pos } else { st.players[0].pos };
        let clear = min_post_clearance(got);
        assert!(
            clear >= reach - 1e-9,
            "case {k}: {} from {start:?} v {vel:?} ended {clear} from a post centre",
            if ball { "ball" } else { "player" }
        );
    }
}

#[test]
fn player_player_overlap_resolution_leaves_them_0_6_apart_with_velocity_times_minus_0_1() {
    let mut m = new_match(2, 0, 4);
    let ids: Vec<PlayerId> = m.state().players.iter().map(|p| p.id).collect();
    m.place_ball(FAR_BALL, Vec2::ZERO).unwrap();
    m.place_player(
        ids[0],
        Vec2::new(20.0, 10.0),
        Vec2::new(0.1, 0.0),
        Some(0.0),
    )
    .unwrap();
    m.place_player(
        ids[1],
        Vec2::new(20.5, 10.0),
        Vec2::new(-0.1, 0.0),
        Some(0.0),
    )
    .unwrap();
    m.step(&[]).unwrap();
    let st = m.state();
    let (a, b) = (&st.players[0], &st.players[1]);
    let d = a.pos.distance(b.pos);
    assert!(d >= 0.6, "still overlapping: {d}");
    close(d, 0.6, 1e-9, "separation");
    // moved symmetrically about the midpoint 20.25 (after the move to 20.1 and 20.4)
    close(a.pos.x, 20.25 - 0.3, 1e-9, "a x");
    close(b.pos.x, 20.25 + 0.3, 1e-9, "b x");
    close(a.vel.x, 0.1 * 0.4 * -0.1, 1e-15, "a v × −0.1");
    close(b.vel.x, -0.1 * 0.4 * -0.1, 1e-15, "b v × −0.1");
    assert!(a.flags.player_collision && b.flags.player_collision);
}

#[test]
fn ball_player_overlap_moves_both_equally_to_contact_0_385() {
    let mut m = solo(Vec2::new(20.0, 0.0), 0.0, Vec2::new(20.2, 0.0));
    m.place_ball(Vec2::new(20.2, 0.0), Vec2::new(0.1, 0.0))
        .unwrap();
    step1(&mut m, Command::NoOp);
    let st = m.state();
    // the ball moved to 20.3 before the collision pass; midpoint 20.15
    close(st.ball.pos.x, 20.15 + 0.1925, 1e-9, "ball x");
    close(st.players[0].pos.x, 20.15 - 0.1925, 1e-9, "player x");
    close(
        st.ball.pos.distance(st.players[0].pos),
        0.385,
        1e-9,
        "contact",
    );
    close(st.ball.vel.x, 0.1 * 0.94 * -0.1, 1e-15, "ball v × −0.1");
    assert!(st.players[0].flags.ball_collision);
}

// ---------------------------------------------------------------------------------------------
// Ball speed cap, noise bounds, goal line
// ---------------------------------------------------------------------------------------------

#[test]
fn ball_speed_cap_3_0_is_reached_only_by_kicking_a_moving_ball() {
    let mut m = kick_setup(0.0, 0.385);
    m.place_ball(Vec2::new(0.385, 20.0), Vec2::new(2.0, 0.0))
        .unwrap();
    step1(
        &mut m,
        Command::Kick {
            power: 100.0,
            dir: 0.0,
        },
    );
    close(m.state().ball.pos.x - 0.385, 3.0, 1e-12, "2.0 + 2.7 capped");
    close(m.state().ball.vel.x, 3.0 * 0.94, 1e-12, "stored");
}

/// `quiet()` with noise on, except the sources named false.
fn noisy(kick: bool, ball: bool, player: bool) -> SimConfig {
    let mut cfg = quiet();
    cfg.deterministic = false;
    if !kick {
        cfg.player_types[0].kick_rand = 0.0;
    }
    if !ball {
        cfg.ball.rand = 0.0;
    }
    if !player {
        cfg.player.player_rand = 0.0;
    }
    cfg
}

/// Largest deviation of the ball's first displacement from `want` over `trials` kicks/tackles
/// from the agent at (0, 20) facing `body`, the ball at `ball` with velocity `bvel`.
fn max_deviation(
    cfg: &SimConfig,
    body: f64,
    ball: Vec2,
    bvel: Vec2,
    cmd: Command,
    want: Vec2,
    trials: usize,
) -> f64 {
    let mut m = Match::new(cfg.clone(), &Roster::hfo(1, 0).unwrap(), Seed(77)).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..trials {
        m.place_player(AGENT, Vec2::new(0.0, 20.0), Vec2::ZERO, Some(body))
            .unwrap();
        m.state_mut().players[0].tackle_cycles = 0;
        m.place_ball(ball, bvel).unwrap();
        step1(&mut m, cmd);
        worst = worst.max((m.state().ball.pos - ball).distance(want));
    }
    worst
}

/// Asserts that the worst deviation `worst` of noise `what` stays within `bound` (+ 1e-12) and
/// comes above `floor` (the trials reached near the bound).
#[track_caller]
fn assert_near_bound(worst: f64, bound: f64, floor: f64, what: &str) {
    assert!(worst <= bound + 1e-12, "{what} {worst} > {bound}");
    assert!(worst > floor, "{what} {worst} never came above {floor}");
}

/// [`max_deviation`] of a full-power forward kick of a resting ball at the ideal position
/// (0.385 m ahead of the player) from its noise-free 2.7 m/s, over 3000 trials.
fn ideal_kick_deviation(cfg: &SimConfig) -> f64 {
    let kick = Command::Kick {
        power: 100.0,
        dir: 0.0,
    };
    let at = Vec2::new(0.385, 20.0);
    max_deviation(cfg, 0.0, at, Vec2::ZERO, kick, Vec2::new(2.7, 0.0), 3000)
}

#[test]
fn kick_noise_from_rest_at_the_ideal_position_is_at_most_0_1() {
    let cfg = noisy(true, false, false);
    let worst = ideal_kick_deviation(&cfg);
    assert_near_bound(worst, 0.1, 0.09, "kick noise");
    // Worst case: ball at the kickable edge behind, moving at 3.0·0.94 → max_rand 0.2. The caps
    // are non-expansive, so the deviation from the noise-free kick is at most 0.2.
    let ka = cfg.kickable_area(&cfg.player_types[0]);
    let (ball, bvel) = (Vec2::new(ka, 20.0), Vec2::new(2.82, 0.0));
    let back = Command::Kick {
        power: 100.0,
        dir: 180.0,
    };
    let exact = {
        let mut m = Match::new(quiet(), &Roster::hfo(1, 0).unwrap(), Seed(1)).unwrap();
        m.place_player(AGENT, Vec2::new(0.0, 20.0), Vec2::ZERO, Some(PI))
            .unwrap();
        m.place_ball(ball, bvel).unwrap();
        step1(&mut m, back);
        m.state().ball.pos - ball
    };
    let worst = max_deviation(&cfg, PI, ball, bvel, back, exact, 3000);
    // (0.1 is the ideal position's bound.)
    assert_near_bound(worst, 0.2, 0.1, "worst-case kick noise");
}

#[test]
fn ball_movement_noise_at_speed_2_7_is_at_most_0_135() {
    let cfg = noisy(false, true, false);
    let worst = ideal_kick_deviation(&cfg);
    assert_near_bound(worst, 0.135, 0.12, "ball noise");
}

#[test]
fn tackle_noise_for_a_resting_ball_at_a_near_certain_tackle_is_about_0_3() {
    let cfg = noisy(true, false, false);
    let at = Vec2::new(0.6, 20.0);
    // p(success) = 1 − 0.3⁶ ≈ 0.9993; the rare failures leave the ball in place (deviation 2.7),
    // so run few enough trials that a failure is unlikely and check it did not happen.
    let worst = max_deviation(
        &cfg,
        0.0,
        at,
        Vec2::ZERO,
        Command::Tackle { dir: 0.0 },
        Vec2::new(2.7, 0.0),
        400,
    );
    let fail = 0.3f64.powi(6);
    let bound = 0.1 * 2.0 * (0.5 + 0.5 * (1.0 - fail) + 0.5);
    close(bound, 0.3, 1e-3, "tackle noise bound");
    assert_near_bound(worst, bound, 0.27, "tackle noise");
}

#[test]
fn turn_noise_is_plus_minus_10_percent() {
    let cfg = noisy(false, false, true);
    let mut m = Match::new(cfg, &Roster::hfo(1, 0).unwrap(), Seed(78)).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..2000 {
        m.place_player(AGENT, Vec2::new(-20.0, 20.0), Vec2::ZERO, Some(0.0))
            .unwrap();
        step1(&mut m, Command::Turn { moment: 100.0 });
        let b = m.state().players[0].body.to_degrees();
        lo = lo.min(b);
        hi = hi.max(b);
    }
    assert!(lo >= 90.0 - 1e-9 && hi <= 110.0 + 1e-9, "[{lo}, {hi}]");
    assert!(
        lo < 90.5 && hi > 109.5,
        "noise range too narrow: [{lo}, {hi}]"
    );
}

#[test]
fn goal_needs_the_ball_past_x_52_585_within_7_07_and_out_of_bounds_lags_one_cycle() {
    let msg = |m: &mut Match| m.step(&[]).unwrap().referee_message();
    // Straight along +x at y = 3: 51.0 → 52.0 (in play) → 52.94 (GOAL).
    let mut m = solo(Vec2::new(10.0, -20.0), 0.0, FAR_BALL);
    m.place_ball(Vec2::new(51.0, 3.0), Vec2::new(1.0, 0.0))
        .unwrap();
    assert!(matches!(msg(&mut m), Some(RefereeMessage::InGame(_))));
    assert_eq!(msg(&mut m), Some(RefereeMessage::Goal { unum: -1 }));
    // Resting between 52.5 and 52.585 (in the goal mouth, not entirely past the line): no goal,
    // out of bounds.
    let mut m = solo(Vec2::new(10.0, -20.0), 0.0, FAR_BALL);
    m.place_ball(Vec2::new(52.55, 0.0), Vec2::ZERO).unwrap();
    assert_eq!(msg(&mut m), Some(RefereeMessage::OutOfBounds));
    // Leaving over the touch line: out of bounds is declared one cycle after the ball left.
    let mut m = solo(Vec2::new(10.0, -20.0), 0.0, FAR_BALL);
    m.place_ball(Vec2::new(30.0, 33.5), Vec2::new(0.0, 1.0))
        .unwrap();
    assert!(matches!(msg(&mut m), Some(RefereeMessage::InGame(_))));
    assert!(m.state().ball.pos.y > 34.0);
    assert_eq!(msg(&mut m), Some(RefereeMessage::OutOfBounds));
    // Beside the post (|y| > 7.07 + 0.145, so no post contact): no goal, out a cycle later.
    let mut m = solo(Vec2::new(10.0, -20.0), 0.0, FAR_BALL);
    m.place_ball(Vec2::new(52.0, 7.3), Vec2::new(1.0, 0.0))
        .unwrap();
    assert!(matches!(msg(&mut m), Some(RefereeMessage::InGame(_))));
    assert_eq!(msg(&mut m), Some(RefereeMessage::OutOfBounds));
}
