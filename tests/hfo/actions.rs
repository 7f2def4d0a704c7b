//! librcsc's command shaping of the HFO actions, one rule per test, and the trial reset
//! distributions by sampling.

use halffield::hfo::{Action, to_command};
use halffield::hfo::{Env, TaskConfig};
use halffield::seed::Seed;
use halffield::sim::{Command, Match, MatchState, Roster, SimConfig, Vec2};

/// The power of the dash command the server receives for `Dash(power, 0)` from player 0.
fn forward_dash(power: f64, st: &MatchState, cfg: &SimConfig) -> f64 {
    match to_command(
        Action::Dash {
            power,
            direction: 0.0,
        },
        st,
        cfg,
        0,
    )
    .0
    {
        Command::Dash { power, dir } => {
            assert_eq!(dir, 0.0, "a forward dash keeps its direction");
            power
        }
        other => panic!("Dash({power}, 0) sent {other:?}"),
    }
}

fn world(offense: usize, defense: usize) -> (MatchState, SimConfig) {
    let cfg = SimConfig::deterministic();
    let m = Match::new(
        cfg.clone(),
        &Roster::hfo(offense, defense).unwrap(),
        Seed(1),
    )
    .unwrap();
    let mut st = m.state().clone();
    st.players[0].pos = Vec2::new(30.0, 0.0);
    st.players[0].vel = Vec2::ZERO;
    st.players[0].body = 0.0;
    st.ball.pos = Vec2::new(40.0, 5.0);
    (st, cfg)
}

#[test]
fn dash_direction_is_rounded_to_45_degree_steps_half_even() {
    let (st, cfg) = world(1, 0);
    for (dir, want) in [
        (142.881, 135.0),
        (22.5, 0.0),
        (67.5, 90.0),
        (-157.5, -180.0),
        (-10.0, 0.0),
    ] {
        let (c, ok) = to_command(
            Action::Dash {
                power: 100.0,
                direction: dir,
            },
            &st,
            &cfg,
            0,
        );
        assert_eq!(
            c,
            Command::Dash {
                power: 100.0,
                dir: want
            },
            "dir {dir}"
        );
        assert!(ok);
    }
}

#[test]
fn conserve_dash_power_cuts_to_stamina_and_to_the_speed_cap() {
    let (mut st, cfg) = world(1, 0);
    st.players[0].stamina = 30.0;
    assert_eq!(forward_dash(100.0, &st, &cfg), 80.0);
    assert_eq!(forward_dash(-100.0, &st, &cfg), -40.0);
    st.players[0].stamina = 8000.0;
    st.players[0].vel = Vec2::new(0.6, 0.0);
    // 0.6 + 0.006·P ≤ 1.05  ⇒  P = 75
    assert_eq!(forward_dash(100.0, &st, &cfg), 75.0);
}

#[test]
fn turn_is_prescaled_by_the_inertia_and_clamped() {
    let (mut st, cfg) = world(1, 0);
    st.players[0].vel = Vec2::new(0.4, 0.0);
    assert_eq!(
        to_command(Action::Turn { direction: 90.0 }, &st, &cfg, 0).0,
        Command::Turn { moment: 180.0 }
    );
    assert_eq!(
        to_command(Action::Turn { direction: 30.0 }, &st, &cfg, 0).0,
        Command::Turn { moment: 90.0 }
    );
    st.players[0].vel = Vec2::ZERO;
    assert_eq!(
        to_command(
            Action::Turn {
                direction: -2.33225
            },
            &st,
            &cfg,
            0
        )
        .0,
        Command::Turn { moment: -2.332 }
    );
}

#[test]
fn kick_is_sent_only_when_librcsc_thinks_the_ball_is_kickable() {
    let (mut st, cfg) = world(1, 0);
    let kick = Action::Kick {
        power: 100.0,
        direction: 0.0,
    };
    assert_eq!(to_command(kick, &st, &cfg, 0), (Command::NoOp, false));
    // 1.05 m: the server would accept it, librcsc's 1.03 m buffer refuses.
    st.ball.pos = st.players[0].pos + Vec2::new(1.05, 0.0);
    assert_eq!(to_command(kick, &st, &cfg, 0), (Command::NoOp, false));
    st.ball.pos = st.players[0].pos + Vec2::new(0.97, 0.0);
    assert_eq!(
        to_command(kick, &st, &cfg, 0),
        (
            Command::Kick {
                power: 100.0,
                dir: 0.0
            },
            true
        )
    );
}

#[test]
fn catch_aims_22_62_degrees_past_the_ball_and_only_for_goalies() {
    let (mut st, cfg) = world(1, 1);
    let g = st.players.iter().position(|p| p.goalie).unwrap();
    st.players[g].pos = Vec2::new(50.0, 0.0);
    st.players[g].body = std::f64::consts::PI;
    st.ball.pos = Vec2::new(49.0, 0.0); // dead ahead
    let (c, ok) = to_command(Action::Catch, &st, &cfg, g);
    assert!(ok);
    let Command::Catch { dir } = c else {
        panic!("{c:?}")
    };
    assert!((dir - 22.62).abs() < 0.01, "{dir}");
    assert_eq!(
        to_command(Action::Catch, &st, &cfg, 0),
        (Command::NoOp, false)
    );
}

#[test]
fn frozen_players_send_nothing_and_noop_reports_failure() {
    let (mut st, cfg) = world(1, 0);
    assert_eq!(
        to_command(Action::NoOp, &st, &cfg, 0),
        (Command::Turn { moment: 0.0 }, false)
    );
    st.players[0].tackle_cycles = 5;
    assert_eq!(
        to_command(
            Action::Dash {
                power: 100.0,
                direction: 0.0
            },
            &st,
            &cfg,
            0
        ),
        (Command::NoOp, false)
    );
}

#[test]
fn reset_distributions_match_hfo_placement() {
    let mut env = Env::new(TaskConfig::preset("empty-goal").unwrap()).unwrap();
    env.reset(Some(4)).unwrap();
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for _ in 0..2000 {
        env.reset(None).unwrap();
        let st = env.state().unwrap();
        let b = st.ball.pos;
        assert!((0.0..=10.5).contains(&b.x) && b.y.abs() <= 27.2, "{b:?}");
        let p = st.players[0].pos;
        assert!((-0.1..=52.5).contains(&p.x) && p.y.abs() <= 27.2, "{p:?}");
        assert!(st.players[0].vel == Vec2::ZERO && st.players[0].stamina == 8000.0);
        sx += b.x;
        sy += b.y;
        n += 1.0;
    }
    assert!(
        (sx / n - 5.25).abs() < 0.3 && (sy / n).abs() < 1.0,
        "ball mean ({}, {})",
        sx / n,
        sy / n
    );

    let mut env = Env::new(TaskConfig::preset("penalty").unwrap()).unwrap();
    env.reset(Some(4)).unwrap();
    for _ in 0..50 {
        env.reset(None).unwrap();
        let st = env.state().unwrap();
        assert_eq!(st.ball.pos, Vec2::new(41.5, 0.0));
        let agent = st.players.iter().find(|p| !p.goalie).unwrap();
        assert_eq!(agent.pos, Vec2::new(41.4, 0.0)); // offense on ball: ball − (0.1, 0)
        let g = st.players.iter().find(|p| p.goalie).unwrap();
        assert_eq!(g.pos, Vec2::new(52.5, 0.0));
    }
}

/// `MOVE` (and `INTERCEPT`) toward a ball several cycles away dashes at full power, as librcsc's
/// long-step self intercept does (`SelfInterceptV13::predictLongStep`, `(dash 100)` in HFO's
/// logs), not at a power trimmed to arrive just in time.
#[test]
fn move_to_a_far_ball_dashes_at_full_power() {
    let (mut st, cfg) = world(1, 0);
    // Ball straight ahead, at rest, 10 m away: no turn needed.
    st.ball.pos = Vec2::new(40.0, 0.0);
    st.ball.vel = Vec2::ZERO;
    for a in [Action::Move, Action::Intercept] {
        match to_command(a, &st, &cfg, 0) {
            (Command::Dash { power, dir }, true) => {
                assert_eq!((power, dir), (100.0, 0.0), "{a:?}")
            }
            other => panic!("{a:?}: {other:?}"),
        }
    }
}
