//! Invariants of the simulation under long seeded random rollouts with every noise source on
//! (1v0, 1v1 with the goalie, 4v4, 11v11), fed random body commands that include out-of-range,
//! NaN and ±inf parameters, plus typed errors (never panics) for bad rosters, configs and states.

use halffield::sim::Vec2Ext;
use std::f64::consts::PI;

use crate::common::{chase_command, roster_11v11};
// Parameter values a fuzzer would send (ordinary, out of range, extreme, non-finite): the
// distribution of `halffield fuzz`.
use halffield::hfo::fuzz::param;
use halffield::seed::{Rng, Seed, Stream};
use halffield::sim::config::SimConfig;
use halffield::sim::field::{GOAL_POST_RADIUS, POSTS};
use halffield::sim::{Command, Event, Match, PlayerId, Roster, SimError, Slot, Snapshot, Vec2};

/// A random body command.
fn random_command(rng: &mut Rng) -> Command {
    match rng.below(8) {
        0 => Command::NoOp,
        1 | 2 => Command::Dash {
            power: param(rng, -100.0, 100.0),
            dir: param(rng, -180.0, 180.0),
        },
        3 => Command::Turn {
            moment: param(rng, -180.0, 180.0),
        },
        4 => Command::Kick {
            power: param(rng, -100.0, 100.0),
            dir: param(rng, -180.0, 180.0),
        },
        5 => Command::Tackle {
            dir: param(rng, -180.0, 180.0),
        },
        6 => Command::Catch {
            dir: param(rng, -180.0, 180.0),
        },
        _ => Command::Move {
            x: param(rng, -52.5, 52.5),
            y: param(rng, -34.0, 34.0),
        },
    }
}

fn non_finite(c: &Command) -> bool {
    !c.is_finite()
}

/// Checks every invariant of a state after a step; `context` names the step for messages.
///
/// `crowded`: objects were packed around a post on purpose. The collision pass ignores posts
/// (rcssserver `collisions()`, physics.md §5.1 step 1 and §13), so there an object that collided
/// may legitimately be pushed into a post, even past its centre; its next move pushes it out.
fn check_invariants(m: &Match, events: &[Event], context: &str, crowded: bool) {
    let st = m.state();
    let cfg = m.config();
    assert!(!st.has_non_finite(), "{context}: non-finite state");
    let ty = &cfg.player_types[0];
    let pmax = ty.player_speed_max * (1.0 + cfg.player.player_rand) + 1e-9;
    let bmax = cfg.ball.speed_max * (1.0 + cfg.ball.rand) + 1e-9;
    // Stored velocities are post-decay: the speed of the move itself is |v| / decay.
    let bspeed = st.ball.vel.length() / cfg.ball.decay;
    assert!(bspeed <= bmax, "{context}: ball speed {bspeed} > {bmax}");
    let trial_started = events
        .iter()
        .any(|e| matches!(e, Event::TrialStarted { .. }));
    let ball_collided = st.players.iter().any(|p| p.flags.ball_collision);
    for p in &st.players {
        let who = format!("{context}: {:?}", p.id);
        assert!(
            p.capacity.is_finite() && p.neck.is_finite(),
            "{who}: non-finite"
        );
        let speed = p.vel.length() / ty.player_decay;
        assert!(speed <= pmax, "{who}: speed {speed} > {pmax}");
        assert!(
            (0.0..=cfg.stamina.stamina_max).contains(&p.stamina),
            "{who}: stamina {}",
            p.stamina
        );
        assert!(
            (ty.effort_min..=ty.effort_max).contains(&p.effort),
            "{who}: effort {}",
            p.effort
        );
        assert!(
            (cfg.stamina.recover_min..=1.0).contains(&p.recovery),
            "{who}: recovery {}",
            p.recovery
        );
        assert!(
            (0.0..=cfg.stamina.stamina_capacity).contains(&p.capacity),
            "{who}: capacity {}",
            p.capacity
        );
        assert!(
            (-PI..=PI).contains(&p.body),
            "{who}: body {} not normalised",
            p.body
        );
    }
    // Posts: a trial placement may drop a defender anywhere (the server runs no collision pass
    // there), so only moved objects are checked. A centre is never inside a post; an object that
    // did not collide with another one this step is entirely clear of every post.
    if !trial_started {
        let check = |pos: Vec2, radius: f64, collided: bool, what: &str| {
            for c in POSTS {
                let d = pos.distance(c);
                assert!(
                    d >= GOAL_POST_RADIUS || (crowded && collided),
                    "{context}: {what} centre {pos:?} inside the post {c:?} ({d}, collided: {collided})"
                );
                if !collided {
                    assert!(
                        d >= GOAL_POST_RADIUS + radius - 1e-9,
                        "{context}: {what} at {pos:?} overlaps the post {c:?} ({d})"
                    );
                }
            }
        };
        check(st.ball.pos, cfg.ball.size, ball_collided, "ball");
        for p in &st.players {
            let collided = p.flags.ball_collision || p.flags.player_collision;
            check(p.pos, ty.player_size, collided, &format!("{:?}", p.id));
        }
    }
}

struct Tally {
    steps: usize,
    kicks: usize,
    tackles: usize,
    catches: usize,
    rejected_non_finite: usize,
    collisions: usize,
    post_hits: usize,
    trials: usize,
}

/// A seeded rollout of `steps` cycles with noise on; every step is checked.
fn rollout(roster: &Roster, seed: u64, steps: usize, chase_share: u64) -> Tally {
    let mut m = Match::new(SimConfig::default(), roster, Seed(seed)).unwrap();
    let mut rng = Seed(seed).stream(Stream::Policy, 0);
    let n = m.state().players.len();
    let ids: Vec<PlayerId> = m.state().players.iter().map(|p| p.id).collect();
    let mut t = Tally {
        steps: 0,
        kicks: 0,
        tackles: 0,
        catches: 0,
        rejected_non_finite: 0,
        collisions: 0,
        post_hits: 0,
        trials: 0,
    };
    let mut cmds = vec![Command::NoOp; n];
    for k in 0..steps {
        for (i, c) in cmds.iter_mut().enumerate() {
            *c = if rng.below(100) < chase_share {
                chase_command(&mut rng, m.state(), i)
            } else {
                random_command(&mut rng)
            };
        }
        let context = format!("seed {seed} step {k} ({n} players)");
        let report = m
            .step(&cmds)
            .unwrap_or_else(|e| panic!("{context}: step failed: {e}"));
        let events = report.events.to_vec();
        for (i, c) in cmds.iter().enumerate() {
            if non_finite(c) {
                let got = events.iter().any(
                    |e| matches!(e, Event::CommandRejected { player, .. } if *player == ids[i]),
                );
                assert!(got, "{context}: {c:?} of {:?} not rejected", ids[i]);
                t.rejected_non_finite += 1;
            }
        }
        for e in &events {
            match e {
                Event::Kicked { .. } => t.kicks += 1,
                Event::Tackled { .. } => t.tackles += 1,
                Event::Caught { .. } => t.catches += 1,
                Event::TrialStarted { .. } => t.trials += 1,
                _ => {}
            }
        }
        let st = m.state();
        t.collisions += st
            .players
            .iter()
            .filter(|p| p.flags.ball_collision || p.flags.player_collision)
            .count();
        t.post_hits += st.players.iter().filter(|p| p.flags.post_collision).count();
        check_invariants(&m, &events, &context, false);
        t.steps += 1;
    }
    eprintln!(
        "seed {seed}, {n} players, {} steps: {} kicks, {} tackles, {} catches, {} non-finite \
         rejected, {} collisions, {} post hits, {} trials",
        t.steps,
        t.kicks,
        t.tackles,
        t.catches,
        t.rejected_non_finite,
        t.collisions,
        t.post_hits,
        t.trials
    );
    t
}

#[test]
fn rollout_1v0_keeps_every_invariant() {
    let t = rollout(&Roster::hfo(1, 0).unwrap(), 1, 60_000, 60);
    assert!(t.kicks > 100 && t.rejected_non_finite > 100 && t.trials > 10);
}

#[test]
fn rollout_1v1_with_goalie_keeps_every_invariant() {
    let t = rollout(&Roster::hfo(1, 1).unwrap(), 2, 60_000, 60);
    assert!(t.kicks > 100 && t.catches > 10 && t.tackles > 100);
}

#[test]
fn rollout_4v4_keeps_every_invariant() {
    let t = rollout(&Roster::hfo(4, 4).unwrap(), 3, 30_000, 70);
    assert!(t.kicks > 100 && t.collisions > 100);
}

#[test]
fn rollout_11v11_keeps_every_invariant() {
    let t = rollout(&roster_11v11(), 4, 12_000, 70);
    assert!(t.kicks > 100 && t.collisions > 500, "{}", t.collisions);
}

/// Everybody packed into the goal mouth around the posts, re-packed every 20 cycles: the
/// collision pass pushes objects into posts, the next move must push them out again.
#[test]
fn crowded_goal_mouth_never_leaves_anything_inside_a_post() {
    let mut m = Match::new(SimConfig::default(), &Roster::hfo(5, 5).unwrap(), Seed(5)).unwrap();
    let mut rng = Seed(5).stream(Stream::Policy, 1);
    let ids: Vec<PlayerId> = m.state().players.iter().map(|p| p.id).collect();
    let mut post_hits = 0;
    for k in 0..4_000 {
        if k % 20 == 0 {
            let c = POSTS[rng.below(2) as usize];
            for id in &ids {
                let pos = c + Vec2::polar(rng.uniform(0.0, 1.2), rng.uniform(-PI, PI));
                let vel = Vec2::polar(rng.uniform(0.0, 0.5), rng.uniform(-PI, PI));
                m.place_player(*id, pos, vel, Some(rng.uniform(-PI, PI)))
                    .unwrap();
            }
            let bp = c + Vec2::polar(rng.uniform(0.0, 1.0), rng.uniform(-PI, PI));
            m.place_ball(bp, Vec2::polar(rng.uniform(0.0, 3.0), rng.uniform(-PI, PI)))
                .unwrap();
            m.state_mut().referee.over_time = None;
        }
        let cmds: Vec<Command> = (0..ids.len())
            .map(|i| {
                if rng.below(2) == 0 {
                    chase_command(&mut rng, m.state(), i)
                } else {
                    random_command(&mut rng)
                }
            })
            .collect();
        let events = m.step(&cmds).unwrap().events.to_vec();
        post_hits += m
            .state()
            .players
            .iter()
            .filter(|p| p.flags.post_collision)
            .count();
        check_invariants(&m, &events, &format!("goal mouth step {k}"), true);
    }
    assert!(post_hits > 50, "only {post_hits} post hits");
}

#[test]
fn every_non_finite_command_is_rejected_for_every_player_state() {
    let mut m = Match::new(SimConfig::default(), &Roster::hfo(2, 2).unwrap(), Seed(9)).unwrap();
    let ids: Vec<PlayerId> = m.state().players.iter().map(|p| p.id).collect();
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN];
    let mut cases = Vec::new();
    for &b in &bad {
        cases.extend([
            Command::Dash { power: b, dir: 0.0 },
            Command::Dash {
                power: 100.0,
                dir: b,
            },
            Command::Turn { moment: b },
            Command::Kick { power: b, dir: 0.0 },
            Command::Kick {
                power: 100.0,
                dir: b,
            },
            Command::Tackle { dir: b },
            Command::Catch { dir: b },
            Command::Move { x: b, y: 0.0 },
            Command::Move { x: 0.0, y: b },
        ]);
    }
    for (k, c) in cases.iter().enumerate() {
        // also while the ball is kickable by everyone and a player is frozen by a tackle
        let ball = m.state().players[0].pos + Vec2::new(0.5, 0.0);
        for (j, id) in ids.iter().enumerate() {
            let at = ball + Vec2::polar(0.6, k as f64 + 1.5 * j as f64);
            m.place_player(*id, at, Vec2::ZERO, None).unwrap();
        }
        m.place_ball(ball, Vec2::ZERO).unwrap();
        if k % 2 == 0 {
            m.state_mut().players[1].tackle_cycles = 5;
        }
        let before = m.state().clone();
        let cmds = vec![*c; ids.len()];
        let events = m.step(&cmds).unwrap().events.to_vec();
        for id in &ids {
            let n = events
                .iter()
                .filter(|e| matches!(e, Event::CommandRejected { player, .. } if player == id))
                .count();
            assert_eq!(n, 1, "{c:?} by {id:?}: {events:?}");
        }
        assert!(
            !events.iter().any(|e| matches!(
                e,
                Event::Kicked { .. } | Event::Tackled { .. } | Event::Caught { .. }
            )),
            "{c:?} took effect: {events:?}"
        );
        // a rejected dash debits nothing: stamina can only have recovered
        for (a, b) in before.players.iter().zip(&m.state().players) {
            assert!(
                b.stamina >= a.stamina,
                "{c:?}: stamina {} -> {}",
                a.stamina,
                b.stamina
            );
        }
        assert!(!m.state().has_non_finite());
    }
}

// ---------------------------------------------------------------------------------------------
// Typed errors
// ---------------------------------------------------------------------------------------------

#[test]
fn bad_rosters_are_typed_errors() {
    for (o, d) in [(0, 0), (11, 0), (1, 12), (0, 5)] {
        assert!(
            matches!(Roster::hfo(o, d), Err(SimError::InvalidRoster(_))),
            "hfo({o}, {d})"
        );
    }
    let s = |unum: u8, goalie: bool| Slot { unum, goalie };
    let bad = [
        Roster {
            left: vec![s(0, false)],
            right: vec![],
        },
        Roster {
            left: vec![s(12, false)],
            right: vec![],
        },
        Roster {
            left: vec![s(3, false), s(3, false)],
            right: vec![],
        },
        Roster {
            left: vec![s(1, false)],
            right: vec![s(1, true), s(2, true)],
        },
        Roster {
            left: (1..=11).map(|u| s(u, false)).chain([s(5, false)]).collect(),
            right: vec![],
        },
    ];
    for r in &bad {
        assert!(
            matches!(
                Match::new(SimConfig::default(), r, Seed(1)),
                Err(SimError::InvalidRoster(_))
            ),
            "{r:?}"
        );
    }
    // An empty roster is legal (ball only) and steps.
    let mut m = Match::new(SimConfig::default(), &Roster::default(), Seed(1)).unwrap();
    for _ in 0..50 {
        m.step(&[]).unwrap();
    }
}

/// Every floating-point field of the config, as a TOML path (`ball.decay`,
/// `player_types.0.player_size`, …), found by walking the serialised defaults.
fn float_fields() -> Vec<Vec<String>> {
    fn walk(v: &toml::Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
        match v {
            toml::Value::Float(_) => out.push(path.clone()),
            toml::Value::Table(t) => {
                for (k, x) in t {
                    path.push(k.clone());
                    walk(x, path, out);
                    path.pop();
                }
            }
            toml::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    path.push(i.to_string());
                    walk(x, path, out);
                    path.pop();
                }
            }
            _ => {}
        }
    }
    let v = toml::Value::try_from(SimConfig::default()).unwrap();
    let mut out = Vec::new();
    walk(&v, &mut Vec::new(), &mut out);
    out
}

fn with_field(path: &[String], x: f64) -> String {
    let mut v = toml::Value::try_from(SimConfig::default()).unwrap();
    let mut cur = &mut v;
    for k in path {
        cur = match cur {
            toml::Value::Table(t) => t.get_mut(k).unwrap(),
            toml::Value::Array(a) => &mut a[k.parse::<usize>().unwrap()],
            _ => unreachable!(),
        };
    }
    *cur = toml::Value::Float(x);
    toml::to_string(&v).unwrap()
}

#[test]
fn non_finite_config_values_are_typed_errors() {
    let fields = float_fields();
    assert!(
        fields.len() > 50,
        "only {} float fields found",
        fields.len()
    );
    let mut accepted = Vec::new();
    for f in &fields {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let text = with_field(f, x);
            match SimConfig::from_toml_str(&text) {
                Err(SimError::InvalidConfig(_)) => {}
                Err(e) => panic!("{}: unexpected error {e}", f.join(".")),
                Ok(_) => accepted.push(format!("{} = {x}", f.join("."))),
            }
        }
    }
    assert!(
        accepted.is_empty(),
        "non-finite values accepted: {accepted:?}"
    );
}

#[test]
fn malformed_configs_are_typed_errors() {
    for text in [
        "[ball]\ndecay = 2.0\n",
        "[ball]\nsize = -1.0\n",
        "[ball]\nsize = \"big\"\n",
        "player_types = []\n",
        "[collision]\nmax_passes = 0\n",
        "[collision]\nbackend = \"octree\"\n",
        "[dash]\nmin_dash_power = 200.0\n",
        // empty command ranges would make `f64::clamp` panic in the step
        "[dash]\nmin_moment = 200.0\n",
        "[dash]\nmin_dash_angle = 10.0\nmax_dash_angle = -10.0\n",
        "[kick]\nmin_power = 1.0\nmax_power = 0.0\n",
        "[dash]\nmax_dash_power = nan\n",
        "[[player_types]]\ndash_power_rate = inf\n",
        "nonsense = 1\n",
        "[ball\n",
    ] {
        assert!(
            matches!(
                SimConfig::from_toml_str(text),
                Err(SimError::InvalidConfig(_))
            ),
            "{text:?}"
        );
    }
    let mut cfg = SimConfig::default();
    cfg.ball.decay = f64::NAN;
    assert!(matches!(
        Match::new(cfg, &Roster::hfo(1, 0).unwrap(), Seed(1)),
        Err(SimError::InvalidConfig(_))
    ));
}

#[test]
fn bad_states_and_calls_are_typed_errors() {
    let cfg = SimConfig::default();
    let mut m = Match::new(cfg.clone(), &Roster::hfo(1, 1).unwrap(), Seed(1)).unwrap();
    assert!(matches!(
        m.step(&[Command::NoOp; 3]),
        Err(SimError::TooManyCommands {
            given: 3,
            players: 2
        })
    ));
    let stranger = PlayerId {
        side: halffield::sim::Side::Left,
        unum: 3,
    };
    assert_eq!(
        m.place_player(stranger, Vec2::ZERO, Vec2::ZERO, None),
        Err(SimError::UnknownPlayer(stranger))
    );
    let id = m.state().players[0].id;
    assert!(matches!(
        m.place_player(id, Vec2::new(f64::NAN, 0.0), Vec2::ZERO, None),
        Err(SimError::InvalidState(_))
    ));
    assert!(matches!(
        m.place_player(id, Vec2::ZERO, Vec2::ZERO, Some(f64::INFINITY)),
        Err(SimError::InvalidState(_))
    ));
    assert!(matches!(
        m.place_ball(Vec2::ZERO, Vec2::new(0.0, f64::NEG_INFINITY)),
        Err(SimError::InvalidState(_))
    ));
    // A NaN written through state_mut is refused by the next step, and the match stays usable.
    let good = m.state().players[0].stamina;
    m.state_mut().players[0].stamina = f64::NAN;
    assert!(matches!(m.step(&[]), Err(SimError::InvalidState(_))));
    m.state_mut().players[0].stamina = good;
    m.step(&[]).unwrap();
    // Snapshots with bad contents.
    let snap = m.snapshot();
    let mut s = snap.clone();
    s.state.ball.pos.x = f64::NAN;
    assert!(matches!(
        Match::from_snapshot(cfg.clone(), s),
        Err(SimError::InvalidState(_))
    ));
    let mut s: Snapshot = snap.clone();
    s.state.players[1].player_type = 7;
    assert!(matches!(
        Match::from_snapshot(cfg.clone(), s),
        Err(SimError::InvalidState(_))
    ));
    let mut bad_cfg = cfg.clone();
    bad_cfg.collision.max_passes = 0;
    assert!(matches!(
        Match::from_snapshot(bad_cfg, snap),
        Err(SimError::InvalidConfig(_))
    ));
}

#[test]
fn state_edits_that_change_the_roster_shape_are_typed_errors() {
    let cfg = SimConfig::default();
    let mut m = Match::new(cfg.clone(), &Roster::hfo(1, 1).unwrap(), Seed(1)).unwrap();
    // a player type the config does not have
    m.state_mut().players[0].player_type = 3;
    assert!(matches!(m.step(&[]), Err(SimError::InvalidState(_))));
    m.state_mut().players[0].player_type = 0;
    m.step(&[]).unwrap();
    // a player added or removed behind the match's back
    let extra = m.state().players[0].clone();
    m.state_mut().players.push(extra);
    assert!(matches!(m.step(&[]), Err(SimError::InvalidState(_))));
    m.state_mut().players.truncate(1);
    assert!(matches!(m.step(&[]), Err(SimError::InvalidState(_))));
}
