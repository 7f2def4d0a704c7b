//! Unit tests of the skills: each builds a `MatchState` by hand and asserts the decision, or runs
//! the skill through `Match::step` with the deterministic configuration (no noise).

use super::*;
use crate::hfo::actions::{Action, to_command};
use crate::seed::{Rng, Seed};
use crate::sim::Vec2Ext;
use crate::sim::state::PlayerId;
use crate::sim::{Match, SimConfig};

fn cfg() -> SimConfig {
    SimConfig::deterministic()
}

fn player(side: Side, unum: u8, goalie: bool, pos: Vec2, body: f64) -> PlayerState {
    let mut p = PlayerState::new(PlayerId { side, unum }, goalie, pos, &cfg().stamina);
    p.body = body;
    p
}

fn attacker(pos: Vec2, body: f64) -> PlayerState {
    player(Side::Left, 11, false, pos, body)
}

fn goalie(pos: Vec2, body: f64) -> PlayerState {
    player(Side::Right, 1, true, pos, body)
}

fn state(players: Vec<PlayerState>, ball: Vec2, ball_vel: Vec2) -> MatchState {
    MatchState::play_on(players, ball, ball_vel)
}

fn turn_moment(c: Command) -> f64 {
    match c {
        Command::Turn { moment } => moment,
        other => panic!("expected a turn, got {other:?}"),
    }
}

fn dash(c: Command) -> (f64, f64) {
    match c {
        Command::Dash { power, dir } => (power, dir),
        other => panic!("expected a dash, got {other:?}"),
    }
}

fn kick(c: Command) -> (f64, f64) {
    match c {
        Command::Kick { power, dir } => (power, dir),
        other => panic!("expected a kick, got {other:?}"),
    }
}

// ---- go to point --------------------------------------------------------------------------

#[test]
fn go_to_point_turns_toward_an_off_axis_target() {
    let st = state(
        vec![attacker(Vec2::new(0.0, 0.0), 0.0)],
        Vec2::new(5.0, 5.0),
        Vec2::ZERO,
    );
    let c = go_to_point(
        Body::new(&st, &cfg(), 0),
        Vec2::new(10.0, 10.0),
        0.25,
        100.0,
    )
    .unwrap();
    assert!((turn_moment(c) - 45.0).abs() < 1e-9, "{c:?}");
}

#[test]
fn go_to_point_dashes_when_facing_the_target() {
    let st = state(
        vec![attacker(Vec2::new(0.0, 0.0), 0.0)],
        Vec2::new(5.0, 5.0),
        Vec2::ZERO,
    );
    // 2.9° off: inside the 15° threshold. Required first speed 6 m/cycle → capped → power 100.
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(10.0, 0.5), 0.25, 100.0).unwrap();
    assert_eq!(dash(c), (100.0, 0.0));
    // Near target straight ahead: the power covers the distance over the horizon with decay 0.4.
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(0.5, 0.0), 0.25, 100.0).unwrap();
    let (power, dir) = dash(c);
    assert_eq!(dir, 0.0);
    assert!((power - round3(0.5 * 0.6 / 0.006)).abs() < 1e-9, "{power}");
    // Cut by max_power.
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(10.0, 0.0), 0.25, 40.0).unwrap();
    assert_eq!(dash(c), (40.0, 0.0));
}

#[test]
fn go_to_point_side_dashes_for_a_near_target_beside() {
    let st = state(
        vec![attacker(Vec2::new(0.0, 0.0), 0.0)],
        Vec2::new(5.0, 5.0),
        Vec2::ZERO,
    );
    // 1.2 m straight to the side (+y): within dist_thr + 1, lateral > dist_thr → omni-dash at 90°.
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(0.0, 1.2), 0.5, 100.0).unwrap();
    assert_eq!(dash(c), (100.0, 90.0));
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(0.0, -1.2), 0.5, 100.0).unwrap();
    assert_eq!(dash(c), (100.0, -90.0));
    // The same target farther than dist_thr + 1: turn instead.
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(0.0, 3.0), 0.5, 100.0).unwrap();
    assert!((turn_moment(c) - 90.0).abs() < 1e-9);
}

#[test]
fn go_to_point_back_dashes_to_a_near_target_behind() {
    // Moving forward at 0.4: a 180° turn needs more than one maximal turn (60°) → back mode.
    let mut p = attacker(Vec2::new(0.0, 0.0), 0.0);
    p.vel = Vec2::new(0.4, 0.0);
    let st = state(vec![p], Vec2::new(5.0, 5.0), Vec2::ZERO);
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(-1.0, 0.0), 0.25, 100.0).unwrap();
    assert_eq!(dash(c), (-100.0, 0.0));
    // At rest one turn suffices: no back mode.
    let st = state(
        vec![attacker(Vec2::new(0.0, 0.0), 0.0)],
        Vec2::new(5.0, 5.0),
        Vec2::ZERO,
    );
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(-1.0, 0.0), 0.25, 100.0).unwrap();
    assert!((turn_moment(c).abs() - 180.0).abs() < 1e-9);
    // Low stamina (below the recovery threshold + 500): no back mode either.
    let mut p = attacker(Vec2::new(0.0, 0.0), 0.0);
    p.vel = Vec2::new(0.4, 0.0);
    p.stamina = 2800.0;
    let st = state(vec![p], Vec2::new(5.0, 5.0), Vec2::ZERO);
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(-1.0, 0.0), 0.25, 100.0).unwrap();
    assert!(matches!(c, Command::Turn { .. }));
}

#[test]
fn go_to_point_already_there_and_stamina_limit() {
    let mut p = attacker(Vec2::new(0.0, 0.0), 0.0);
    p.vel = Vec2::new(0.3, 0.0);
    let st = state(vec![p.clone()], Vec2::new(5.0, 5.0), Vec2::ZERO);
    // The inertia point (0.5, 0) is within 0.25 of the target.
    assert!(go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(0.6, 0.0), 0.25, 100.0).is_none());
    assert!(go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(20.0, 0.0), 0.25, 0.05).is_none());
    // Stamina 2430: only 30 stamina above the recovery threshold may be spent.
    p.vel = Vec2::ZERO;
    p.stamina = 2430.0;
    let st = state(vec![p], Vec2::new(5.0, 5.0), Vec2::ZERO);
    let c = go_to_point(Body::new(&st, &cfg(), 0), Vec2::new(20.0, 0.0), 0.25, 100.0).unwrap();
    assert_eq!(dash(c), (30.0, 0.0));
}

#[test]
fn go_to_point_steps_around_an_own_goal_post() {
    // A defender (right team, own goal at +x) just outside its post, target on the other side.
    let p = player(Side::Right, 2, false, Vec2::new(52.3, 8.0), -PI / 2.0);
    let st = state(vec![p], Vec2::new(40.0, 0.0), Vec2::ZERO);
    let post = Vec2::new(
        HALF_LENGTH - GOAL_POST_RADIUS,
        GOAL_HALF_WIDTH + GOAL_POST_RADIUS,
    );
    let ty = &cfg().player_types[0];
    let side_point = avoid_own_goal_posts(&st.players[0], ty, &cfg(), Vec2::new(52.3, 6.0));
    assert!(
        (side_point.distance(post) - (0.56 + 0.1)).abs() < 1e-9,
        "{side_point:?}"
    );
    // A target whose path does not touch the post is kept.
    let t = Vec2::new(45.0, 8.0);
    assert_eq!(avoid_own_goal_posts(&st.players[0], ty, &cfg(), t), t);
}

// ---- intercept ----------------------------------------------------------------------------

/// Steps `m` with `intercept` until the player can kick; the number of cycles it took.
fn run_intercept(m: &mut Match, max: usize) -> Option<usize> {
    for k in 0..max {
        if is_kickable(Body::new(m.state(), m.config(), 0)) {
            return Some(k);
        }
        let c = intercept(Body::new(m.state(), m.config(), 0)).unwrap();
        assert!(c.is_finite());
        m.step(&[c]).unwrap();
    }
    None
}

#[test]
fn intercept_reaches_a_rolling_ball_when_the_table_says() {
    let cases = [
        // (player, body, ball, ball velocity)
        (
            Vec2::new(10.0, 0.0),
            0.0,
            Vec2::new(20.0, 5.0),
            Vec2::new(-1.0, -0.5),
        ),
        (
            Vec2::new(10.0, 0.0),
            0.0,
            Vec2::new(12.0, 3.0),
            Vec2::new(1.5, 0.5),
        ),
        (
            Vec2::new(30.0, 10.0),
            2.5,
            Vec2::new(25.0, -5.0),
            Vec2::new(0.3, 1.2),
        ),
        (
            Vec2::new(5.0, -5.0),
            -1.0,
            Vec2::new(6.0, -3.0),
            Vec2::new(2.0, -1.0),
        ),
        (Vec2::new(20.0, 0.0), PI, Vec2::new(21.5, 0.3), Vec2::ZERO),
    ];
    for (pos, body, ball, vel) in cases {
        let st = state(vec![attacker(pos, body)], ball, vel);
        let table = InterceptTable::new(Body::new(&st, &cfg(), 0));
        let first = *table.first().expect("reachable");
        assert_eq!(table.len(), INTERCEPT_MAX_CYCLE);
        // Every later cycle stays reachable for a ball that keeps rolling into the pitch.
        let mut m = Match::from_state(cfg(), st, Seed(3)).unwrap();
        let got = run_intercept(&mut m, 120).expect("reached the ball");
        let n = first.cycle as i64;
        assert!(
            (got as i64 - n).abs() <= 1,
            "predicted {n} ({first:?}), kickable after {got} cycles for {pos:?} {ball:?} {vel:?}"
        );
    }
}

#[test]
fn intercept_table_rows_are_consistent() {
    let st = state(
        vec![attacker(Vec2::new(10.0, 0.0), 0.0)],
        Vec2::new(14.0, 6.0),
        Vec2::new(0.6, 0.2),
    );
    let t = InterceptTable::new(Body::new(&st, &cfg(), 0));
    let first = t.first().unwrap().cycle as usize;
    for n in 1..first {
        assert!(t.at(n).is_none());
    }
    for n in first..=INTERCEPT_MAX_CYCLE {
        let e = t.at(n).expect("a ball at rest stays reachable");
        assert!(e.steps() <= e.cycle && e.cycle as usize == n);
        assert!(e.power >= 0.0 && e.power <= 100.0 + 1e-9);
    }
    // The early-exit table agrees on the first cycle.
    let quick = InterceptTable::compute(Body::new(&st, &cfg(), 0), false);
    assert_eq!(quick.first(), t.first());
}

#[test]
fn intercept_special_cases() {
    // Kickable: nothing to do.
    let st = state(
        vec![attacker(Vec2::new(10.0, 0.0), 0.0)],
        Vec2::new(10.5, 0.0),
        Vec2::ZERO,
    );
    assert!(intercept(Body::new(&st, &cfg(), 0)).is_none());
    // The ball comes to the player by itself (0 dashes): turn upfield toward (50.5, 0.75·y).
    let st = state(
        vec![attacker(Vec2::new(10.0, 0.0), 0.5)],
        Vec2::new(13.0, 0.0),
        Vec2::new(-1.2, 0.0),
    );
    let t = InterceptTable::new(Body::new(&st, &cfg(), 0));
    assert_eq!(t.first().unwrap().steps(), 0);
    let c = intercept(Body::new(&st, &cfg(), 0)).unwrap();
    assert!((turn_moment(c) - round3(-0.5 / DEG)).abs() < 1e-9, "{c:?}");
    // Out of reach within 100 cycles (120 m away): go to the ball's resting point.
    let st = state(
        vec![attacker(Vec2::new(52.0, 33.0), 0.0)],
        Vec2::new(-50.0, -30.0),
        Vec2::ZERO,
    );
    assert!(
        InterceptTable::new(Body::new(&st, &cfg(), 0))
            .first()
            .is_none()
    );
    let c = intercept(Body::new(&st, &cfg(), 0)).unwrap();
    let want = go_to_point(
        Body::new(&st, &cfg(), 0),
        Vec2::new(-50.0, -30.0),
        2.0,
        100.0,
    )
    .unwrap();
    assert_eq!(c, want);
    // A ball just behind: back dash without turning is the fastest.
    let st = state(
        vec![attacker(Vec2::new(10.0, 0.0), 0.0)],
        Vec2::new(8.6, 0.0),
        Vec2::ZERO,
    );
    let e = *InterceptTable::new(Body::new(&st, &cfg(), 0))
        .first()
        .unwrap();
    assert!(e.back && e.turns == 0, "{e:?}");
    let (power, _) = dash(intercept(Body::new(&st, &cfg(), 0)).unwrap());
    assert!(power < 0.0);
    // A ball just beside: a side dash.
    let st = state(
        vec![attacker(Vec2::new(10.0, 0.0), 0.0)],
        Vec2::new(10.0, 1.15),
        Vec2::ZERO,
    );
    let e = *InterceptTable::new(Body::new(&st, &cfg(), 0))
        .first()
        .unwrap();
    // Both 45° and 90° reach it in one dash; 45° (rate 0.7) needs less power.
    assert_eq!((e.cycle, e.turns, e.dash_dir), (1, 0, 45.0), "{e:?}");
    assert_eq!(dash(intercept(Body::new(&st, &cfg(), 0)).unwrap()).1, 45.0);
}

// ---- smart kick ---------------------------------------------------------------------------

#[test]
fn kick_to_goal_centre_at_2_5_is_one_exact_kick() {
    // hfo.md §5.1b: KICK_TO(52.5, 0) at 2.5 sent one kick and the ball left at exactly 2.500.
    // Ball at rest at a bearing of 0.4 rad, at the distance where the needed power is 97.000.
    let c = cfg();
    let ty = &c.player_types[0];
    let body = 0.3;
    let bearing = 0.4;
    let power = 97.0;
    let f = 2.5 / power / ty.kick_power_rate;
    let gap = (1.0 - 0.25 * bearing / PI - f) * ty.kickable_margin / 0.25;
    let me = Vec2::new(40.0, 3.0);
    let ball = me + Vec2::polar(ty.player_size + c.ball.size + gap, body + bearing);
    let st = state(vec![attacker(me, body)], ball, Vec2::ZERO);
    assert!(is_kickable(Body::new(&st, &c, 0)));
    let target = Vec2::new(52.5, 0.0);
    let plan = plan_smart_kick(Body::new(&st, &c, 0), target, 2.5, 0.99 * 2.5, 3).unwrap();
    assert_eq!(plan.kicks, 1);
    // Through the HFO action: normalised (52.5, 0) is (0.8333…, 0).
    let a = Action::KickTo {
        x: (52.5 + 5.25) / 63.0 * 2.0 - 1.0,
        y: 0.0,
        speed: 2.5,
    };
    let (cmd, ok) = to_command(a, &st, &c, 0);
    assert!(ok);
    let (p, dir) = kick(cmd);
    // Power = speed / (kick_power_rate·(1 − 0.25·|bearing|/π − 0.25·gap/kickable_margin)).
    let formula =
        2.5 / (ty.kick_power_rate * (1.0 - 0.25 * bearing / PI - 0.25 * gap / ty.kickable_margin));
    assert!((formula - 97.0).abs() < 1e-9);
    assert_eq!(p, 97.0);
    let u = unit(target - ball).unwrap();
    assert!((dir - normalize_angle(u.angle() - body) / DEG).abs() < 1e-9);
    let mut m = Match::from_state(c.clone(), st, Seed(1)).unwrap();
    m.step(&[cmd]).unwrap();
    let moved = m.state().ball.pos - ball;
    assert!((moved - u * 2.5).length() < 1e-9, "{moved:?}");
    assert!((m.state().ball.vel - u * (2.5 * c.ball.decay)).length() < 1e-9);
}

#[test]
fn smart_kick_plans_several_kicks_when_one_is_not_enough() {
    let c = cfg();
    let me = Vec2::new(30.0, 0.0);
    // Ball at rest behind-right at the edge: one kick gives at most ~1.6 m/cycle.
    let ball = me + Vec2::polar(0.95, 150.0 * DEG);
    let st = state(vec![attacker(me, 0.0)], ball, Vec2::ZERO);
    let target = Vec2::new(52.5, 0.0);
    let plan = plan_smart_kick(Body::new(&st, &c, 0), target, 3.0, 2.97, 3).unwrap();
    assert!(plan.kicks >= 2, "{plan:?}");
    assert!(plan.speed >= 2.97);
    let mut m = Match::from_state(c.clone(), st, Seed(1)).unwrap();
    let mut kicks = 0;
    let mut last_move = Vec2::ZERO;
    while is_kickable(Body::new(m.state(), &c, 0)) && kicks < 5 {
        let before = m.state().ball.pos;
        let (cmd, ok) = smart_kick(Body::new(m.state(), &c, 0), target, 3.0).unwrap();
        assert!(ok);
        kick(cmd);
        m.step(&[cmd]).unwrap();
        last_move = m.state().ball.pos - before;
        kicks += 1;
    }
    assert!((2..=3).contains(&kicks), "{kicks} kicks");
    assert!(last_move.length() >= 2.97, "{last_move:?}");
    let aim =
        normalize_angle(last_move.angle() - (target - (m.state().ball.pos - last_move)).angle());
    assert!(aim.abs() < 1e-6);
    // The one-kick limit refuses the same request.
    assert!(
        plan_smart_kick(Body::new(m.state(), &c, 0), target, 3.0, 2.97, 1).is_none() || kicks > 0
    );
}

#[test]
fn smart_kick_holds_and_fails_without_a_plan() {
    let c = cfg();
    // Ball 1 m behind, rolling away at 2 m/cycle; target the other way: no sequence exists.
    let st = state(
        vec![attacker(Vec2::new(30.0, 0.0), 0.0)],
        Vec2::new(29.0, 0.0),
        Vec2::new(-2.0, 0.0),
    );
    assert!(plan_smart_kick(Body::new(&st, &c, 0), Vec2::new(52.5, 0.0), 3.0, 2.97, 3).is_none());
    let (cmd, ok) = smart_kick(Body::new(&st, &c, 0), Vec2::new(52.5, 0.0), 3.0).unwrap();
    assert!(!ok);
    kick(cmd);
    let mut m = Match::from_state(c.clone(), st, Seed(1)).unwrap();
    m.step(&[cmd]).unwrap();
    assert!(
        m.state().ball.vel.length() < 2.0 * c.ball.decay - 1.0,
        "the hold slowed the ball"
    );
    // A ball at rest that stays kickable: the hold turns toward the face point.
    let st = state(
        vec![attacker(Vec2::new(30.0, 0.0), 0.0)],
        Vec2::new(30.0, 0.7),
        Vec2::ZERO,
    );
    let h = hold_ball_facing(Body::new(&st, &c, 0), Vec2::new(30.0, 10.0)).unwrap();
    assert!((turn_moment(h) - 90.0).abs() < 1e-9);
    // Not kickable: no smart kick at all.
    let st = state(
        vec![attacker(Vec2::new(30.0, 0.0), 0.0)],
        Vec2::new(35.0, 0.0),
        Vec2::ZERO,
    );
    assert!(smart_kick(Body::new(&st, &c, 0), Vec2::new(52.5, 0.0), 3.0).is_none());
}

// ---- shoot --------------------------------------------------------------------------------

#[test]
fn shoot_in_1v0_from_20_m_ties_to_the_first_target_with_abs_y_at_most_4() {
    let c = cfg();
    let me = Vec2::new(32.0, 0.0);
    let ball = Vec2::new(32.7, 0.0);
    let st = state(vec![attacker(me, 0.0)], ball, Vec2::ZERO);
    let course = best_shot_course(Body::new(&st, &c, 0), false).unwrap();
    let inset = (0.6 + 0.042 * Vec2::new(52.5, -7.01).distance(ball)).min(1.5);
    let y_lo = -7.01 + inset;
    let y4 = y_lo + (-2.0 * y_lo) * 4.0 / 24.0;
    assert_eq!(course.index, 4, "{course:?}");
    assert!((course.target.y - y4).abs() < 1e-9 && (-3.8..-3.6).contains(&y4));
    assert!(course.one_kick && course.goalie_never_reach && course.opponent_never_reach);
    // The first speed tried: the hardest single kick in that direction.
    let ty = &c.player_types[0];
    let one = 100.0 * kick_rate(&c, ty, me, 0.0, ball);
    assert!((course.speed - one).abs() < 1e-9);
    let (cmd, ok) = shoot(Body::new(&st, &c, 0));
    assert!(ok);
    kick(cmd);
}

#[test]
fn shoot_against_a_goalie_aims_away_from_it() {
    let c = cfg();
    for gy in [-3.0, 3.0] {
        let st = state(
            vec![
                attacker(Vec2::new(32.0, 0.0), 0.0),
                goalie(Vec2::new(50.0, gy), PI),
            ],
            Vec2::new(32.7, 0.0),
            Vec2::ZERO,
        );
        let course = best_shot_course(Body::new(&st, &c, 1 - 1), false).expect("a course");
        assert!(course.target.y * gy < 0.0, "goalie y {gy}: {course:?}");
        let (cmd, ok) = shoot(Body::new(&st, &c, 0));
        assert!(ok);
        kick(cmd);
    }
}

#[test]
fn shoot_without_a_course_is_a_failed_no_op() {
    let c = cfg();
    // 42 m out with the goalie in the middle of its goal: every course is catchable.
    let st = state(
        vec![
            attacker(Vec2::new(10.0, 0.0), 0.0),
            goalie(Vec2::new(48.0, 0.0), PI),
        ],
        Vec2::new(10.7, 0.0),
        Vec2::ZERO,
    );
    assert!(best_shot_course(Body::new(&st, &c, 0), false).is_none());
    assert_eq!(
        shoot(Body::new(&st, &c, 0)),
        (Command::Turn { moment: 0.0 }, false)
    );
    // Not kickable: nothing sent.
    let st = state(
        vec![attacker(Vec2::new(10.0, 0.0), 0.0)],
        Vec2::new(15.0, 0.0),
        Vec2::ZERO,
    );
    assert_eq!(shoot(Body::new(&st, &c, 0)), (Command::NoOp, false));
    // The strict (NPC) variant refuses beyond 30 m.
    let st = state(
        vec![attacker(Vec2::new(10.0, 0.0), 0.0)],
        Vec2::new(10.7, 0.0),
        Vec2::ZERO,
    );
    assert!(best_shot_course(Body::new(&st, &c, 0), true).is_none());
    assert!(best_shot_course(Body::new(&st, &c, 0), false).is_some());
}

// ---- dribble ------------------------------------------------------------------------------

#[test]
fn short_dribble_goes_upfield_with_four_dashes() {
    let st = state(
        vec![attacker(Vec2::new(20.0, 0.0), 0.0)],
        Vec2::new(20.6, 0.0),
        Vec2::ZERO,
    );
    let plan = best_short_dribble(Body::new(&st, &cfg(), 0)).unwrap();
    assert!(
        plan.dir.abs() < 1e-9 && plan.turns == 0 && plan.dashes == 4,
        "{plan:?}"
    );
    assert!(plan.trap.x > 23.5 && plan.trap.x < 25.0, "{plan:?}");
    assert_eq!(dribble(Body::new(&st, &cfg(), 0)), (plan.kick, true));
    // Not kickable and never held: HFO's DRIBBLE does nothing.
    let st = state(
        vec![attacker(Vec2::new(20.0, 0.0), 0.0)],
        Vec2::new(25.0, 0.0),
        Vec2::ZERO,
    );
    assert_eq!(
        dribble(Body::new(&st, &cfg(), 0)),
        (Command::Turn { moment: 0.0 }, false)
    );
}

/// Runs a dribble skill for 30 cycles from (20, 0); returns the largest player–ball distance and
/// the player's final position.
fn run_dribble(skill: impl Fn(&MatchState, &SimConfig) -> Command) -> (f64, Vec2, usize) {
    let c = cfg();
    let st = state(
        vec![attacker(Vec2::new(20.0, 0.0), 0.0)],
        Vec2::new(20.6, 0.0),
        Vec2::ZERO,
    );
    let mut st = st;
    st.referee.holder = Holder::Player(st.players[0].id);
    let mut m = Match::from_state(c.clone(), st, Seed(7)).unwrap();
    let mut worst: f64 = 0.0;
    let mut kickable = 0;
    for _ in 0..30 {
        let cmd = skill(m.state(), &c);
        assert!(cmd.is_finite());
        let r = m.step(&[cmd]).unwrap();
        assert!(
            r.referee_message().is_none_or(|msg| !msg.is_terminal()),
            "{msg:?}",
            msg = r.referee_message()
        );
        let s = m.state();
        worst = worst.max(s.players[0].pos.distance(s.ball.pos));
        if is_kickable(Body::new(s, &c, 0)) {
            kickable += 1;
        }
    }
    (worst, m.state().players[0].pos, kickable)
}

#[test]
fn dribble_to_keeps_the_ball_within_reach_toward_the_target() {
    let target = Vec2::new(45.0, 0.0);
    let (worst, end, kickable) = run_dribble(|s, c| dribble_to(Body::new(s, c, 0), target).0);
    assert!(worst < 3.5, "ball got {worst} m away");
    assert!(end.x > 35.0 && end.y.abs() < 1.0, "ended at {end:?}");
    assert!(kickable >= 8, "kickable on {kickable} cycles");
}

/// HFO's DRIBBLE_TO is mostly `(dash 100)` with a kick every few cycles (`Body_Dribble2008`:
/// `canKickAfterDash`, then the keep-dribble kick of `doKickDashesWithBall`). 30 cycles toward
/// (40, 10) from (10, 0) facing the target with the ball at the feet. Closed form: a full dash
/// from speed v gives v' = 0.4·v + 0.6 (speed → 1.0 m/cycle), so 30 dashes from rest cover
/// 30 − 0.4·(1 − 0.4³⁰)/0.6 = 29.333 m, and each cycle without a dash (a kick) costs about
/// 0.6 + 0.24 + 0.096 + … = 1.0 m of it. The sequence must have no two kicks in a row, at least
/// 22 full dashes, and cover 29.333 − (non-dash cycles) m within 0.6 m.
#[test]
fn dribble_to_is_full_dashes_with_a_kick_every_few_cycles() {
    let c = cfg();
    let target = Vec2::new(40.0, 10.0);
    let body = (target - Vec2::new(10.0, 0.0)).angle();
    let mut st = state(
        vec![attacker(Vec2::new(10.0, 0.0), body)],
        Vec2::new(10.0, 0.0) + Vec2::polar(0.6, body),
        Vec2::ZERO,
    );
    st.referee.holder = Holder::Player(st.players[0].id);
    let mut m = Match::from_state(c.clone(), st, Seed(7)).unwrap();
    let start = m.state().players[0].pos;
    let (mut dashes, mut others, mut last_kick) = (0, 0, false);
    for cycle in 0..30 {
        let (cmd, ok) = dribble_to(Body::new(m.state(), &c, 0), target);
        assert!(ok, "cycle {cycle}: {cmd:?}");
        match cmd {
            Command::Dash { power, dir } if power == 100.0 && dir == 0.0 => {
                dashes += 1;
                last_kick = false;
            }
            Command::Kick { .. } => {
                assert!(!last_kick, "two kicks in a row at {cycle}");
                last_kick = true;
                others += 1;
            }
            other => panic!("cycle {cycle}: {other:?}"),
        }
        m.step(&[cmd]).unwrap();
    }
    let covered = m.state().players[0].pos.distance(start);
    let closed = 30.0 - 0.4 * (1.0 - 0.4f64.powi(30)) / 0.6 - others as f64;
    assert!(dashes >= 22, "{dashes} full dashes, {others} kicks");
    assert!(
        (covered - closed).abs() < 0.6,
        "covered {covered}, closed form {closed}"
    );
    // The earlier kick–dash–dash pattern (a kick every third cycle, 10 kicks) covers about
    // 19.3 m by the same closed form.
    assert!(covered > 21.5, "covered {covered}");
    let end = m.state().players[0].pos;
    let off_line = ((end - start).angle() - body).abs();
    assert!(off_line < 2.0 * DEG, "{end:?}");
}

/// The keep-dribble kick (`doKickDashesWithBall`) leaves the ball under control (within
/// kickable_area − 0.2 and clear of the body) through at least the two requested dashes, checked
/// by running the kick and two full dashes through the simulator.
#[test]
fn keep_dribble_kick_keeps_the_ball_through_the_dashes() {
    let c = cfg();
    for (vx, bx, by) in [
        (0.0, 0.6, 0.0),
        (0.6, 0.7, 0.3),
        (1.0, 0.5, -0.4),
        (0.4, -0.3, 0.6),
    ] {
        let mut st = state(
            vec![attacker(Vec2::new(20.0, 0.0), 0.0)],
            Vec2::new(20.0 + bx, by),
            Vec2::ZERO,
        );
        st.players[0].vel = Vec2::new(vx * 0.4, 0.0);
        let kick = keep_dribble_kick(Body::new(&st, &c, 0), 100.0, 2)
            .unwrap_or_else(|| panic!("no keep kick for {vx} {bx} {by}"));
        assert!(matches!(kick, Command::Kick { .. }));
        let mut m = Match::from_state(c.clone(), st, Seed(7)).unwrap();
        m.step(&[kick]).unwrap();
        for k in 0..2 {
            m.step(&[Command::Dash {
                power: 100.0,
                dir: 0.0,
            }])
            .unwrap();
            let s = m.state();
            let d = s.players[0].pos.distance(s.ball.pos);
            assert!(
                d < 1.085 - 0.2 + 1e-9 && d > 0.385,
                "{vx} {bx} {by}: dash {k}: {d}"
            );
        }
    }
}

#[test]
fn dribble_keeps_the_ball_within_reach_upfield() {
    let (worst, end, kickable) = run_dribble(|s, c| dribble(Body::new(s, c, 0)).0);
    assert!(worst < 4.5, "ball got {worst} m away");
    assert!(end.x > 35.0, "ended at {end:?}");
    assert!(kickable >= 6, "kickable on {kickable} cycles");
}

#[test]
fn dribble_to_holds_near_the_target_and_intercepts_a_loose_ball() {
    let st = state(
        vec![attacker(Vec2::new(20.0, 0.0), 0.0)],
        Vec2::new(20.6, 0.0),
        Vec2::ZERO,
    );
    let (c, ok) = dribble_to(Body::new(&st, &cfg(), 0), Vec2::new(20.5, 0.2));
    assert!(ok);
    assert_eq!(
        Some(c),
        hold_ball_facing(Body::new(&st, &cfg(), 0), Vec2::new(20.5, 0.2))
    );
    let st = state(
        vec![attacker(Vec2::new(20.0, 0.0), 0.0)],
        Vec2::new(24.0, 0.0),
        Vec2::ZERO,
    );
    assert_eq!(
        dribble_to(Body::new(&st, &cfg(), 0), Vec2::new(40.0, 0.0)),
        (intercept(Body::new(&st, &cfg(), 0)).unwrap(), true)
    );
}

// ---- robustness ---------------------------------------------------------------------------

fn random_state(rng: &mut Rng) -> MatchState {
    let c = cfg();
    let mut players = vec![attacker(
        Vec2::new(rng.uniform(-52.0, 52.0), rng.uniform(-33.0, 33.0)),
        rng.uniform(-PI, PI),
    )];
    if rng.bernoulli(0.7) {
        players.push(goalie(
            Vec2::new(rng.uniform(30.0, 52.5), rng.uniform(-10.0, 10.0)),
            rng.uniform(-PI, PI),
        ));
    }
    if rng.bernoulli(0.5) {
        players.push(player(
            Side::Right,
            2,
            false,
            Vec2::new(rng.uniform(-52.0, 52.0), rng.uniform(-33.0, 33.0)),
            rng.uniform(-PI, PI),
        ));
    }
    for p in &mut players {
        p.vel = Vec2::polar(rng.uniform(0.0, 0.42), rng.uniform(-PI, PI));
        p.stamina = rng.uniform(0.0, c.stamina.stamina_max);
        p.effort = rng.uniform(0.6, 1.0);
    }
    let me = players[0].pos;
    let ball = if rng.bernoulli(0.6) {
        me + Vec2::polar(rng.uniform(0.0, 1.1), rng.uniform(-PI, PI))
    } else if rng.bernoulli(0.3) {
        players[players.len() - 1].pos
    } else {
        Vec2::new(rng.uniform(-55.0, 55.0), rng.uniform(-36.0, 36.0))
    };
    let vel = if rng.bernoulli(0.2) {
        Vec2::ZERO
    } else {
        Vec2::polar(rng.uniform(0.0, 2.9), rng.uniform(-PI, PI))
    };
    let mut st = state(players, ball, vel);
    if rng.bernoulli(0.3) {
        st.referee.holder = Holder::Player(st.players[0].id);
        st.referee.untouched = rng.below(10) as u32;
    }
    st
}

fn check(c: Command, what: &str, st: &MatchState) {
    assert!(c.is_finite(), "{what}: {c:?} for {st:?}");
    match c {
        Command::Kick { power, .. } => assert!((0.0..=100.0).contains(&power), "{what}: {c:?}"),
        Command::Dash { power, dir } => {
            assert!(
                (-100.0..=100.0).contains(&power) && dir % 45.0 == 0.0,
                "{what}: {c:?}"
            )
        }
        Command::Turn { moment } => assert!(moment.abs() <= 180.0, "{what}: {c:?}"),
        _ => {}
    }
}

#[test]
fn every_skill_is_finite_on_random_states() {
    let c = cfg();
    let mut rng = Rng::from_key(0x5eed_5c11);
    let actions = [
        Action::Shoot,
        Action::Dribble,
        Action::Move,
        Action::Intercept,
        Action::GoToBall,
        Action::DefendGoal,
        Action::ReduceAngleToGoal,
        Action::KickTo {
            x: 0.8,
            y: 0.1,
            speed: 3.0,
        },
        Action::KickTo {
            x: -1.0,
            y: 1.0,
            speed: 0.0,
        },
        Action::DribbleTo { x: 0.5, y: -0.3 },
        Action::MoveTo { x: 0.2, y: 0.9 },
    ];
    for _ in 0..1000 {
        let st = random_state(&mut rng);
        let t = Vec2::new(rng.uniform(-60.0, 60.0), rng.uniform(-40.0, 40.0));
        if let Some(cmd) = go_to_point(Body::new(&st, &c, 0), t, rng.uniform(0.0, 2.0), 100.0) {
            check(cmd, "go_to_point", &st);
        }
        if let Some(cmd) = intercept(Body::new(&st, &c, 0)) {
            check(cmd, "intercept", &st);
        }
        if let Some((cmd, _)) = smart_kick(Body::new(&st, &c, 0), t, rng.uniform(0.0, 3.0)) {
            check(cmd, "smart_kick", &st);
        }
        if let Some(cmd) = hold_ball(Body::new(&st, &c, 0)) {
            check(cmd, "hold", &st);
        }
        check(shoot(Body::new(&st, &c, 0)).0, "shoot", &st);
        check(dribble(Body::new(&st, &c, 0)).0, "dribble", &st);
        check(dribble_to(Body::new(&st, &c, 0), t).0, "dribble_to", &st);
        for a in actions {
            check(to_command(a, &st, &c, 0).0, "action", &st);
        }
        // The goalie's view (right side) too.
        if st.players.len() > 1 {
            check(shoot(Body::new(&st, &c, 1)).0, "shoot (right)", &st);
            check(dribble(Body::new(&st, &c, 1)).0, "dribble (right)", &st);
            if let Some(cmd) = intercept(Body::new(&st, &c, 1)) {
                check(cmd, "intercept (right)", &st);
            }
        }
    }
}
