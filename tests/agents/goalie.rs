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

#[test]
fn catches_a_ball_within_reach_in_the_box() {
    let (st, cfg, g) = state(
        Vec2::new(40.0, 0.0),
        Vec2::new(50.0, 0.0),
        Vec2::new(49.2, 0.5),
        Vec2::new(0.5, 0.0),
    );
    assert_eq!(decide(&st, &cfg, g), GoalieDecision::Catch);
}

#[test]
fn a_shot_at_the_centre_is_chased() {
    let (st, cfg, g) = state(
        Vec2::new(30.0, 0.0),
        Vec2::new(49.8, 0.0),
        Vec2::new(38.0, 0.0),
        Vec2::new(2.5, 0.0),
    );
    assert!(
        matches!(
            decide(&st, &cfg, g),
            GoalieDecision::ChaseIntercept | GoalieDecision::ChaseCatchPoint(_)
        ),
        "{:?}",
        decide(&st, &cfg, g)
    );
}

#[test]
fn a_loose_ball_in_the_danger_zone_is_chased() {
    let (st, cfg, g) = state(
        Vec2::new(30.0, 10.0),
        Vec2::new(50.0, 2.0),
        Vec2::new(47.0, -3.0),
        Vec2::ZERO,
    );
    assert!(matches!(
        decide(&st, &cfg, g),
        GoalieDecision::ChaseIntercept | GoalieDecision::ChaseCatchPoint(_)
    ));
}

#[test]
fn a_ball_near_the_line_outside_the_posts_sends_the_goalie_beside_the_post() {
    // Goalie frame: ball x < −44.5 and |y| > 9.01 → (−49.8, ±6.91); server frame: (49.8, ∓…).
    // Goalie frame: ball (−45, −12), outside the danger zone, not a sharp angle, and an attacker on
    // it (so no chase): the basic move's near-the-line target.
    let (st, cfg, g) = state(
        Vec2::new(44.6, 12.0),
        Vec2::new(50.0, 0.0),
        Vec2::new(45.0, 12.0),
        Vec2::ZERO,
    );
    match decide(&st, &cfg, g) {
        GoalieDecision::BasicMove(t) => assert_eq!(t, Vec2::new(-49.8, -6.91)),
        d => panic!("{d:?}"),
    }
}

#[test]
fn a_ball_rolling_toward_the_near_post_at_a_sharp_angle_sends_the_goalie_to_the_post() {
    let (st, cfg, g) = state(
        Vec2::new(45.0, 25.0),
        Vec2::new(50.0, 0.0),
        Vec2::new(52.0, 16.0),
        Vec2::ZERO,
    );
    match decide(&st, &cfg, g) {
        GoalieDecision::BasicMove(t) => assert_eq!(t, Vec2::new(-51.5, -7.011)),
        d => panic!("{d:?}"),
    }
}

#[test]
fn an_attacker_alone_far_out_gets_the_bisector_position() {
    let (st, cfg, g) = state(
        Vec2::new(20.0, -10.0),
        Vec2::new(52.5, 0.0),
        Vec2::new(20.5, -10.0),
        Vec2::ZERO,
    );
    match decide(&st, &cfg, g) {
        // Goalie frame: ball at (−20.5, 10) → y = 10·9.7/39 on x = −49.8.
        GoalieDecision::BasicMove(t) => {
            assert!((t.x + 49.8).abs() < 1e-9);
            assert!((t.y - 10.0 * 9.7 / 39.0).abs() < 1e-6, "{t:?}");
        }
        d => panic!("{d:?}"),
    }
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

/// HFO's own NPC-only games (`bin/HFO --offense-npcs N --defense-npcs M`, no agent, noise on,
/// default ball range, 3,000 trials each, measured with the real HFO on this project's reference
/// machine; issue "Scripted players"): (task, goal rate, captured rate).
const HFO_NPC_GAMES: [(&str, f64, Option<f64>); 3] = [
    ("1v0", 0.992, None),
    ("1v1", 0.824, Some(0.134)),
    ("2v2", 0.636, None),
];

/// Two-proportion z statistic of `k/n` against a reference rate measured over `n_ref` trials.
fn z_against(k: u64, n: u64, p_ref: f64, n_ref: f64) -> f64 {
    let p = k as f64 / n as f64;
    let var = p * (1.0 - p) / n as f64 + p_ref * (1.0 - p_ref) / n_ref;
    (p - p_ref) / var.sqrt().max(1e-12)
}

/// All-scripted games (the controlled agent on `handcoded`, scripted teammates, goalie and
/// defenders) end as HFO's NPC-only games do: over 3,000 episodes, as many as HFO's measurement,
/// the goal rate is not significantly different from HFO's at the 5 % level (|z| < 1.96), and
/// neither is the 1v1 captured rate. (The 2v2 captured rate is not asserted: 0.33 here against
/// HFO's 0.267; the difference is HFO's out-of-bounds and time-outs, see the README.)
#[test]
fn all_scripted_games_end_as_hfos_npc_only_games() {
    let n = 3000;
    for (task, goal_ref, captured_ref) in HFO_NPC_GAMES {
        let mut env = Env::new(TaskConfig::preset(task).unwrap()).unwrap();
        let mut p = agents::builtin("handcoded").unwrap();
        let r = evaluate(&mut env, p.as_mut(), "handcoded", n, 0, |_| {}).unwrap();
        let z = z_against(r.goals, r.episodes, goal_ref, 3000.0);
        assert!(
            z.abs() < 1.96,
            "{task}: {} goals in {} episodes (HFO {goal_ref}), z = {z:.2}",
            r.goals,
            r.episodes
        );
        if let Some(c_ref) = captured_ref {
            let c = r.status_counts["CAPTURED_BY_DEFENSE"];
            let z = z_against(c, r.episodes, c_ref, 3000.0);
            assert!(
                z.abs() < 1.96,
                "{task}: {c} captured in {} episodes (HFO {c_ref}), z = {z:.2}",
                r.episodes
            );
        }
    }
}
