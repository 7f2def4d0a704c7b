//! The Agent2D-like goalie: one scenario per branch of its decision tree, and statistics over
//! seeded episodes with Wilson intervals in the assertions.

use halffield::agents;
use halffield::agents::evaluate;
use halffield::agents::npcs::goalie::{Goalie, GoalieConfig, GoalieDecision, NoopRule};
use halffield::hfo::Env;
use halffield::hfo::TaskConfig;
use halffield::seed::{Seed, Stream};
use halffield::sim::{Match, MatchState, Roster, SimConfig, Vec2};
use halffield::stats::wilson95;

/// A 1v1 state: attacker l11 at `att`, goalie r1 at `goalie` (server frame), ball at `ball`.
fn state(att: Vec2, goalie: Vec2, ball: Vec2, ball_vel: Vec2) -> (MatchState, SimConfig, usize) {
    let cfg = SimConfig::deterministic();
    let m = Match::new(cfg.clone(), &Roster::hfo(1, 1).unwrap(), Seed(1)).unwrap();
    let mut st = m.state().clone();
    let g = st.players.iter().position(|p| p.goalie).unwrap();
    st.players[1 - g].pos = att;
    st.players[g].pos = goalie;
    st.players[g].body = std::f64::consts::FRAC_PI_2; // across the goal mouth
    st.ball.pos = ball;
    st.ball.vel = ball_vel;
    (st, cfg, g)
}

fn decide(st: &MatchState, cfg: &SimConfig, g: usize) -> GoalieDecision {
    let mut k = Goalie::new(GoalieConfig::default());
    let mut r = Seed(1).stream(Stream::Npc, 0);
    k.decide(st, cfg, g, &mut r).0
}

/// The goalie's decision in [`state`] with the four positions given as `[x, y]`.
fn decide_at(
    att: [f64; 2],
    goalie: [f64; 2],
    ball: [f64; 2],
    ball_vel: [f64; 2],
) -> GoalieDecision {
    let v = |[x, y]: [f64; 2]| Vec2::new(x, y);
    let (st, cfg, g) = state(v(att), v(goalie), v(ball), v(ball_vel));
    decide(&st, &cfg, g)
}

/// Whether the goalie chases the ball (intercept or catch point).
fn chases(d: GoalieDecision) -> bool {
    matches!(
        d,
        GoalieDecision::ChaseIntercept | GoalieDecision::ChaseCatchPoint(_)
    )
}

/// The target of a basic-move decision (a panic for any other).
#[track_caller]
fn basic_move(d: GoalieDecision) -> Vec2 {
    match d {
        GoalieDecision::BasicMove(t) => t,
        d => panic!("{d:?}"),
    }
}

#[test]
fn catches_a_ball_within_reach_in_the_box() {
    let d = decide_at([40.0, 0.0], [50.0, 0.0], [49.2, 0.5], [0.5, 0.0]);
    assert_eq!(d, GoalieDecision::Catch);
}

#[test]
fn a_shot_at_the_centre_is_chased() {
    let d = decide_at([30.0, 0.0], [49.8, 0.0], [38.0, 0.0], [2.5, 0.0]);
    assert!(chases(d), "{d:?}");
}

#[test]
fn a_loose_ball_in_the_danger_zone_is_chased() {
    let d = decide_at([30.0, 10.0], [50.0, 2.0], [47.0, -3.0], [0.0, 0.0]);
    assert!(chases(d), "{d:?}");
}

#[test]
fn a_ball_near_the_line_outside_the_posts_sends_the_goalie_beside_the_post() {
    // Goalie frame: ball x < −44.5 and |y| > 9.01 → (−49.8, ±6.91); server frame: (49.8, ∓…).
    // Goalie frame: ball (−45, −12), outside the danger zone, not a sharp angle, and an attacker on
    // it (so no chase): the basic move's near-the-line target.
    let d = decide_at([44.6, 12.0], [50.0, 0.0], [45.0, 12.0], [0.0, 0.0]);
    assert_eq!(basic_move(d), Vec2::new(-49.8, -6.91));
}

#[test]
fn a_ball_rolling_toward_the_near_post_at_a_sharp_angle_sends_the_goalie_to_the_post() {
    let d = decide_at([45.0, 25.0], [50.0, 0.0], [52.0, 16.0], [0.0, 0.0]);
    assert_eq!(basic_move(d), Vec2::new(-51.5, -7.011));
}

#[test]
fn an_attacker_alone_far_out_gets_the_bisector_position() {
    let d = decide_at([20.0, -10.0], [52.5, 0.0], [20.5, -10.0], [0.0, 0.0]);
    // Goalie frame: ball at (−20.5, 10) → y = 10·9.7/39 on x = −49.8.
    let t = basic_move(d);
    assert!((t.x + 49.8).abs() < 1e-9);
    assert!((t.y - 10.0 * 9.7 / 39.0).abs() < 1e-6, "{t:?}");
}

#[test]
fn noop_frequency_matches_the_parameter() {
    let (st, cfg, g) = state(
        Vec2::new(30.0, 0.0),
        Vec2::new(50.0, 0.0),
        Vec2::new(31.0, 0.0),
        Vec2::ZERO,
    );
    for rule in [NoopRule::Probability(0.3), NoopRule::SeedCode] {
        let mut k = Goalie::new(GoalieConfig {
            noop: rule,
            ..GoalieConfig::default()
        });
        let mut r = Seed(5).stream(Stream::Npc, 0);
        let n = 20_000;
        for _ in 0..n {
            k.decide(&st, &cfg, g, &mut r);
        }
        let [lo, hi] = wilson95(k.noop_count, n);
        let p = rule.probability();
        assert!(lo <= p && p <= hi, "{rule:?}: {} of {n}", k.noop_count);
    }
}

/// Full-power shots at the goal centre from HFO's 1v1 start region: the stock goalie stops most.
fn centre_shot_save_rate(noop: f64, episodes: u64) -> (u64, u64) {
    let mut t = TaskConfig::preset("against-keeper").unwrap();
    t.npc.goalie_noop_prob = noop;
    let mut env = Env::new(t).unwrap();
    let mut p = agents::builtin("chase").unwrap();
    let r = evaluate(&mut env, p.as_mut(), "chase", episodes, 21, |_| {}).unwrap();
    (r.episodes - r.goals, r.episodes)
}

#[test]
fn the_stock_goalie_stops_most_centre_shots_and_the_noop_goalie_fewer() {
    let (saved, n) = centre_shot_save_rate(0.0, 400);
    let [lo, _] = wilson95(saved, n);
    assert!(lo > 0.8, "stock goalie saved {saved} of {n}");
    let (saved_easy, n_easy) = centre_shot_save_rate(0.6, 400);
    let [_, hi_easy] = wilson95(saved_easy, n_easy);
    let [lo_stock, _] = wilson95(saved, n);
    assert!(
        hi_easy < lo_stock,
        "no-op goalie saved {saved_easy}/{n_easy}, stock {saved}/{n}"
    );
}

#[test]
fn the_handcoded_attacker_beats_the_goalie_far_more_often_than_chase() {
    let rate = |policy: &str| {
        let mut env = Env::new(TaskConfig::preset("against-keeper").unwrap()).unwrap();
        let mut p = agents::builtin(policy).unwrap();
        let r = evaluate(&mut env, p.as_mut(), policy, 200, 5, |_| {}).unwrap();
        (r.goals, r.episodes)
    };
    let (hc, n) = rate("handcoded");
    let (ch, m) = rate("chase");
    let [hc_lo, _] = wilson95(hc, n);
    let [_, ch_hi] = wilson95(ch, m);
    assert!(hc_lo > 2.0 * ch_hi, "handcoded {hc}/{n}, chase {ch}/{m}");
}

/// Two-proportion z statistic of `k/n` against a reference rate measured over `n_ref` trials.
fn z_against(k: u64, n: u64, p_ref: f64, n_ref: f64) -> f64 {
    let p = k as f64 / n as f64;
    let var = p * (1.0 - p) / n as f64 + p_ref * (1.0 - p_ref) / n_ref;
    (p - p_ref) / var.sqrt().max(1e-12)
}

/// HFO's `against-keeper` result for the `chase` policy (dash at the ball, kick 100 at the goal
/// centre), with `--fullstate`: 16 goals in 2,000 trials (issue 12). The stock goalie, deciding on
/// the exact state, is not significantly different at 5 % over 2,000 episodes (power 0.8 against
/// a true rate of 0.019 or more).
#[test]
fn the_full_state_goalie_stops_straight_shots_as_hfos_does() {
    let t = TaskConfig::preset("against-keeper").unwrap();
    assert!(t.fullstate);
    let mut env = Env::new(t).unwrap();
    let mut p = agents::builtin("chase").unwrap();
    let r = evaluate(&mut env, p.as_mut(), "chase", 2000, 0, |_| {}).unwrap();
    let z = z_against(r.goals, r.episodes, 16.0 / 2000.0, 2000.0);
    assert!(
        z.abs() < 1.96,
        "{} goals in {} (HFO 16 in 2000), z = {z:.2}",
        r.goals,
        r.episodes
    );
}

/// Plays one straight shot: the ball leaves (52.5 − `dist`, `y0`) at `speed` toward the goal
/// point (52.5, `aim_y`), the goalie starts at its basic position (49.8, the bisector y) with its
/// body across the goal, the attacker stands still far to the side. Returns the referee's verdict.
fn straight_shot(dist: f64, y0: f64, aim_y: f64, speed: f64) -> halffield::sim::RefereeMessage {
    use halffield::hfo::npc::Npc;
    use halffield::sim::Command;
    let ball = Vec2::new(52.5 - dist, y0);
    let dir = Vec2::new(52.5, aim_y) - ball;
    let vel = dir * (speed * 0.94 / dir.length());
    let gy = Goalie::target_point(-ball, Vec2::ZERO, 0, 1000, true).y;
    let (st, cfg, g) = state(
        Vec2::new(ball.x, ball.y + 30.0),
        Vec2::new(49.8, -gy),
        ball,
        vel,
    );
    let mut m = Match::new(cfg.clone(), &Roster::hfo(1, 1).unwrap(), Seed(1)).unwrap();
    *m.state_mut() = st;
    m.state_mut().referee.prev_ball = ball;
    let mut k = Goalie::new(GoalieConfig::default());
    let mut r = Seed(1).stream(Stream::Npc, 0);
    for _ in 0..60 {
        let c = k.act(m.state(), &cfg, g, &mut r);
        let mut cmds = [Command::Turn { moment: 0.0 }, Command::Turn { moment: 0.0 }];
        cmds[g] = c;
        if let Some(msg) = m.step(&cmds).unwrap().referee_message()
            && !matches!(msg, halffield::sim::RefereeMessage::InGame(_))
        {
            return msg;
        }
    }
    panic!("no verdict after 60 cycles");
}

/// Agent2D's goalie (full state) against straight full-power shots (3.0 m/cycle, the `chase`
/// policy's kick) at the goal centre from 20, 30 and 40 m, straight on and from 8 m to either
/// side: it reaches every one (HFO's full-state goalie concedes 0.8 % of `chase`'s shots, which
/// also come from the side after the attacker's dash). Even a 20 m shot at the inside of the post
/// (|y| = 6 m) is reached: the goalie side-steps ~1 m a cycle with its body across the goal and
/// needs to cover 6 − 1.3 m in the 8 cycles the ball travels.
#[test]
fn straight_full_power_shots_at_the_centre_are_saved() {
    use halffield::sim::RefereeMessage;
    for dist in [20.0, 30.0, 40.0] {
        for y0 in [-8.0, 0.0, 8.0] {
            let v = straight_shot(dist, y0, 0.0, 3.0);
            assert!(
                matches!(v, RefereeMessage::CapturedByDefense { .. }),
                "shot from {dist} m, y {y0}: {v:?}"
            );
        }
    }
    let v = straight_shot(20.0, 0.0, 6.0, 3.0);
    assert!(
        matches!(v, RefereeMessage::CapturedByDefense { .. }),
        "post shot: {v:?}"
    );
}

/// The see-message perception is seeded and deterministic: two runs of all-scripted 4v4 without
/// `fullstate` (every NPC perceiving) with the same seed end every episode alike and in a
/// bit-identical final state; a different seed gives different games.
#[test]
fn perceiving_npcs_are_deterministic_by_bit_pattern() {
    let run = |seed: u64| {
        let mut env = Env::new(TaskConfig::preset("4v4").unwrap()).unwrap();
        let mut p = agents::builtin("handcoded").unwrap();
        let r = evaluate(&mut env, p.as_mut(), "handcoded", 150, seed, |_| {}).unwrap();
        let st = env.state().unwrap().clone();
        let bits: Vec<u64> = st
            .players
            .iter()
            .flat_map(|p| [p.pos.x, p.pos.y, p.vel.x, p.vel.y, p.body])
            .chain([st.ball.pos.x, st.ball.pos.y, st.ball.vel.x, st.ball.vel.y])
            .map(f64::to_bits)
            .collect();
        (
            r.goals,
            r.status_counts,
            r.avg_episode_steps.to_bits(),
            bits,
        )
    };
    let a = run(3);
    assert_eq!(a, run(3));
    assert_ne!(a.3, run(4).3);
}

/// librcsc's `goalie_best` intercept rule (`Body_Intercept2009::getBestIntercept`): against a
/// shot across the goal mouth, the goalie with its body across the goal (basic move) chases with a
/// dash along its body (here backward, toward +y) instead of turning toward the ball's path first.
/// A shot from (41.17, −6.78) at (1.97, 1.19) m/cycle crosses the goalie's x at y ≈ −1.4; the
/// goalie at (50.04, −3.21) faces −87.9° (the state of a seeded `against-keeper-easy` episode in
/// which the earlier turn-first chase, interrupted by no-op cycles, conceded). This is why a
/// no-op cycle costs Agent2D's goalie one dash, not a turn-and-dash plan.
#[test]
fn a_shot_across_the_goal_is_chased_without_turning() {
    let (mut st, cfg, g) = state(
        Vec2::new(36.0, -9.0),
        Vec2::new(50.04, -3.21),
        Vec2::new(41.17, -6.78),
        Vec2::new(1.97, 1.19),
    );
    st.players[g].body = (-87.9f64).to_radians();
    let mut k = Goalie::new(GoalieConfig::default());
    let mut r = Seed(1).stream(Stream::Npc, 0);
    let (d, c) = k.decide(&st, &cfg, g, &mut r);
    assert_eq!(d, GoalieDecision::ChaseIntercept);
    match c {
        halffield::sim::Command::Dash { power, dir } => {
            assert!(power < 0.0 && dir == 0.0, "{c:?}")
        }
        other => panic!("expected a dash, got {other:?}"),
    }
}
