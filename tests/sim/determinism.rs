//! Bit-for-bit determinism: same seed and commands → identical trajectories (every f64 compared
//! through `to_bits`), a different seed → a different one (noise on), a JSON snapshot taken
//! mid-episode continues identically, and the two collision backends agree bit for bit.

use halffield::sim::Vec2Ext;
use std::f64::consts::PI;

use crate::common::{chase_command, roster_11v11};
use halffield::seed::{Rng, Seed, Stream};
use halffield::sim::config::CollisionBackend;
use halffield::sim::{
    Command, Event, Holder, Match, MatchState, PlayMode, Roster, SimConfig, Snapshot, Vec2,
};

/// Every value of the state as raw bits, in a fixed order (f64 through `to_bits`, so −0.0 ≠ 0.0
/// and any NaN payload would show).
fn bits(st: &MatchState) -> Vec<u64> {
    let mut out = vec![
        st.time,
        u64::from(st.play_mode == PlayMode::PlayOn),
        st.ball.pos.x.to_bits(),
        st.ball.pos.y.to_bits(),
        st.ball.vel.x.to_bits(),
        st.ball.vel.y.to_bits(),
    ];
    for p in &st.players {
        out.extend([
            p.id.unum as u64,
            p.player_type as u64,
            u64::from(p.goalie),
            p.pos.x.to_bits(),
            p.pos.y.to_bits(),
            p.vel.x.to_bits(),
            p.vel.y.to_bits(),
            p.body.to_bits(),
            p.neck.to_bits(),
            p.stamina.to_bits(),
            p.effort.to_bits(),
            p.recovery.to_bits(),
            p.capacity.to_bits(),
            p.tackle_cycles as u64,
            p.catch_ban as u64,
            p.rcg_state_bits() as u64,
        ]);
    }
    let r = &st.referee;
    out.extend([
        r.prev_ball.x.to_bits(),
        r.prev_ball.y.to_bits(),
        r.take_time as u64,
        r.untouched as u64,
        match r.holder {
            Holder::Nobody => u64::MAX,
            Holder::Player(id) => id.unum as u64 + 100 * u64::from(id.side.letter() == 'R'),
        },
        r.trial_start,
        r.over_time.map_or(u64::MAX, |t| t),
        r.trials,
        u64::from(r.finished),
    ]);
    out
}

/// A command source independent of the match's own streams: chase the ball (turn, dash, kick,
/// tackle, catch when close) or act at random, all with finite parameters.
struct Commander {
    rng: Rng,
}

impl Commander {
    fn new(seed: u64) -> Commander {
        Commander {
            rng: Seed(seed).stream(Stream::Policy, 7),
        }
    }

    fn commands(&mut self, st: &MatchState, out: &mut Vec<Command>) {
        out.clear();
        for i in 0..st.players.len() {
            let r = &mut self.rng;
            let c = if r.below(3) == 0 {
                match r.below(5) {
                    0 => Command::Turn {
                        moment: r.uniform(-180.0, 180.0),
                    },
                    1 => Command::Dash {
                        power: r.uniform(-100.0, 100.0),
                        dir: r.uniform(-180.0, 180.0),
                    },
                    2 => Command::Tackle {
                        dir: r.uniform(-180.0, 180.0),
                    },
                    3 => Command::Catch {
                        dir: r.uniform(-180.0, 180.0),
                    },
                    _ => Command::NoOp,
                }
            } else {
                chase_command(r, st, i)
            };
            out.push(c);
        }
    }
}

/// Steps `a` and `b` in lockstep for `steps` cycles with the same commands and asserts that the
/// states (as bits) and the events are identical after every step. Returns the collisions seen.
fn lockstep(a: &mut Match, b: &mut Match, commander: &mut Commander, steps: usize, what: &str) {
    let mut cmds = Vec::new();
    assert_eq!(bits(a.state()), bits(b.state()), "{what}: initial states");
    for k in 0..steps {
        commander.commands(a.state(), &mut cmds);
        let ea: Vec<Event> = a.step(&cmds).unwrap().events.to_vec();
        let eb: Vec<Event> = b.step(&cmds).unwrap().events.to_vec();
        assert_eq!(ea, eb, "{what}: events differ at step {k}");
        let (ba, bb) = (bits(a.state()), bits(b.state()));
        if ba != bb {
            let i = ba.iter().zip(&bb).position(|(x, y)| x != y).unwrap();
            panic!(
                "{what}: states differ at step {k}, word {i}: {:#x} vs {:#x}",
                ba[i], bb[i]
            );
        }
    }
}

/// Two matches from the same start (the kick-off of `roster` under seed `sa`), their random
/// streams seeded `sa` and `sb`.
fn twins(cfg: &SimConfig, roster: &Roster, sa: Seed, sb: Seed) -> (Match, Match) {
    let start = Match::new(cfg.clone(), roster, sa).unwrap().state().clone();
    let a = Match::from_state(cfg.clone(), start.clone(), sa).unwrap();
    let b = Match::from_state(cfg.clone(), start, sb).unwrap();
    (a, b)
}

#[test]
fn same_seed_and_commands_give_bit_identical_trajectories() {
    for (roster, seed, steps) in [
        (Roster::hfo(1, 0).unwrap(), 11, 3000),
        (Roster::hfo(1, 1).unwrap(), 12, 3000),
        (Roster::hfo(4, 4).unwrap(), 13, 2000),
        (roster_11v11(), 14, 1000),
    ] {
        let mut a = Match::new(SimConfig::default(), &roster, Seed(seed)).unwrap();
        let mut b = Match::new(SimConfig::default(), &roster, Seed(seed)).unwrap();
        lockstep(
            &mut a,
            &mut b,
            &mut Commander::new(seed),
            steps,
            &format!("{} players", roster.left.len() + roster.right.len()),
        );
    }
}

#[test]
fn a_different_seed_gives_a_different_trajectory_with_noise_on() {
    let cfg = SimConfig::default();
    let roster = Roster::hfo(2, 2).unwrap();
    // Same start, same commands; only the random streams differ.
    let (mut a, mut b) = twins(&cfg, &roster, Seed(21), Seed(22));
    let mut cmds = Vec::new();
    let mut commander = Commander::new(21);
    let mut first_diff = None;
    for k in 0..50 {
        commander.commands(a.state(), &mut cmds);
        a.step(&cmds).unwrap();
        b.step(&cmds).unwrap();
        if bits(a.state()) != bits(b.state()) {
            first_diff = Some(k);
            break;
        }
    }
    assert!(
        matches!(first_diff, Some(k) if k < 5),
        "noise on, different seeds: first difference at {first_diff:?}"
    );
    // And two fresh matches of different seeds differ from the first placement on.
    let a = Match::new(cfg.clone(), &roster, Seed(21)).unwrap();
    let b = Match::new(cfg, &roster, Seed(22)).unwrap();
    assert_ne!(bits(a.state()), bits(b.state()));
}

#[test]
fn with_noise_off_the_seed_cannot_change_dashes_and_turns() {
    // `--deterministic`: only tackles, placements, exact-overlap directions and the (physically
    // irrelevant) command order draw from the seed.
    let cfg = SimConfig::deterministic();
    let roster = Roster::hfo(3, 3).unwrap();
    let (mut a, mut b) = twins(&cfg, &roster, Seed(31), Seed(32));
    let mut rng = Seed(31).stream(Stream::Policy, 0);
    for k in 0..300 {
        let cmds: Vec<Command> = (0..6)
            .map(|_| match rng.below(3) {
                0 => Command::Turn {
                    moment: rng.uniform(-180.0, 180.0),
                },
                1 => Command::Dash {
                    power: rng.uniform(-100.0, 100.0),
                    dir: rng.uniform(-180.0, 180.0),
                },
                _ => Command::NoOp,
            })
            .collect();
        a.step(&cmds).unwrap();
        b.step(&cmds).unwrap();
        // placements after a trial ends draw from the seed: compare only within the first trial
        if a.state().referee.trials > 1 {
            break;
        }
        assert_eq!(bits(a.state()), bits(b.state()), "step {k}");
    }
}

#[test]
fn json_snapshot_taken_mid_episode_continues_bit_identically() {
    for (roster, backend, seed) in [
        (Roster::hfo(1, 1).unwrap(), CollisionBackend::Pairwise, 41),
        (Roster::hfo(4, 4).unwrap(), CollisionBackend::Pairwise, 42),
        (roster_11v11(), CollisionBackend::RapierPipeline, 43),
    ] {
        let mut cfg = SimConfig::default();
        cfg.collision.backend = backend;
        let mut a = Match::new(cfg.clone(), &roster, Seed(seed)).unwrap();
        let mut commander = Commander::new(seed);
        let mut cmds = Vec::new();
        // Mid-episode: some cycles in, ideally with a trial running and someone frozen.
        for _ in 0..337 {
            commander.commands(a.state(), &mut cmds);
            a.step(&cmds).unwrap();
        }
        let snap = a.snapshot();
        let json = serde_json::to_string(&snap).unwrap();
        let back: Snapshot = serde_json::from_str(&json).unwrap();
        assert_eq!(
            bits(&back.state),
            bits(&snap.state),
            "JSON round trip of the state is not exact"
        );
        assert_eq!(back, snap, "JSON round trip of the snapshot");
        let mut b = Match::from_snapshot(cfg, back).unwrap();
        lockstep(&mut a, &mut b, &mut commander, 1000, "restored from JSON");
    }
}

/// Packs everybody and the ball into a few square metres around `centre`.
fn crowd(m: &mut Match, rng: &mut Rng, centre: Vec2) {
    let ids: Vec<_> = m.state().players.iter().map(|p| p.id).collect();
    for id in ids {
        let pos = centre + Vec2::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
        let vel = Vec2::polar(rng.uniform(0.0, 0.4), rng.uniform(-PI, PI));
        m.place_player(id, pos, vel, Some(rng.uniform(-PI, PI)))
            .unwrap();
    }
    m.place_ball(
        centre,
        Vec2::polar(rng.uniform(0.0, 2.0), rng.uniform(-PI, PI)),
    )
    .unwrap();
    m.state_mut().referee.over_time = None;
}

#[test]
fn collision_backends_give_bit_identical_trajectories_in_a_crowded_11v11() {
    let mut cfg_a = SimConfig::default();
    cfg_a.collision.backend = CollisionBackend::Pairwise;
    let mut cfg_b = cfg_a.clone();
    cfg_b.collision.backend = CollisionBackend::RapierPipeline;
    let roster = roster_11v11();
    let mut a = Match::new(cfg_a, &roster, Seed(51)).unwrap();
    let mut b = Match::new(cfg_b, &roster, Seed(51)).unwrap();
    let mut commander = Commander::new(51);
    let mut placer = Seed(51).stream(Stream::Env, 0);
    let mut collisions = 0usize;
    let mut cmds = Vec::new();
    for k in 0..1500 {
        if k % 25 == 0 {
            // the same packing for both (same placer draws)
            let centre = Vec2::new(placer.uniform(5.0, 50.0), placer.uniform(-30.0, 30.0));
            let mut p2 = placer.clone();
            crowd(&mut a, &mut placer, centre);
            crowd(&mut b, &mut p2, centre);
        }
        commander.commands(a.state(), &mut cmds);
        let ea = a.step(&cmds).unwrap().events.to_vec();
        let eb = b.step(&cmds).unwrap().events.to_vec();
        assert_eq!(ea, eb, "events at step {k}");
        assert_eq!(bits(a.state()), bits(b.state()), "state at step {k}");
        collisions += a
            .state()
            .players
            .iter()
            .filter(|p| p.flags.player_collision || p.flags.ball_collision)
            .count();
    }
    assert!(
        collisions > 5000,
        "only {collisions} collisions: not crowded"
    );
}
