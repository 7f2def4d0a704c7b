//! HFO's `ShootGenerator`: shot courses, their scores, and SHOOT.

use super::*;
use crate::sim::Vec2Ext;

/// One shot course of the shoot generator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotCourse {
    /// Index of the target among the 25 (0 = the −y post side in the own frame).
    pub index: usize,
    /// Target point on the goal line (global frame).
    pub target: Vec2,
    /// First ball speed, m/cycle.
    pub speed: f64,
    /// Cycles the ball needs to reach the target.
    pub ball_steps: u32,
    /// One kick reaches `speed`.
    pub one_kick: bool,
    /// The goalie can never get near the course.
    pub goalie_never_reach: bool,
    /// No field opponent can ever get near the course.
    pub opponent_never_reach: bool,
    /// `evaluateCourses` score.
    pub score: f64,
}

/// HFO's `ShootGenerator` (`hfo.md` §5.4, `npc.md` §4.2): the best-scoring shot course, or `None`
/// when the ball is not kickable, there is no course, or (`limit_30m`, the NPC's strict shoot)
/// the player is more than 30 m from the goal centre. HFO's SHOOT action uses `limit_30m = false`.
///
/// 25 targets between the posts inset by min(1.5, 0.6 + 0.042·dist); for each, first speeds from
/// max((d + 5)·0.06, one-kick maximum, 1.5) in steps of 0.3 up to 3.0 until a course is safe from
/// the goalie and every opponent for good; courses are rejected when the goalie (inertia point +
/// dash/turn cycles, catch area 1.30 m in the penalty area, 2 % distance noise allowance) or a
/// field opponent can get there before the ball (a course the ball can never complete, from more
/// than 50 m out, counts as a one-step course without checks, as in librcsc). Score (1 + 50·one
/// kick + 100·goalie never + 100·opponents never) · goalie_rate · y_rate; ties go to the first
/// generated course.
pub fn best_shot_course(b: Body<'_>, limit_30m: bool) -> Option<ShotCourse> {
    best_shot_course_on_beliefs(b, limit_30m, &[])
}

/// [`best_shot_course`] on a perceived state whose players were last seen `ages[i]` cycles ago
/// (librcsc's `posCount`; missing entries are 0, the full state): `maybeGoalieCatch` gives the
/// goalie up to min(posCount, 5) cycles of bonus in the penalty area (outside it,
/// min(posCount − 1, 1) − 1) and, its body unseen last cycle, no turns; `opponentCanReach`
/// ignores a field player unseen for more than 10 cycles and gives one up to 1 cycle of bonus
/// and, its body unseen, one turn; both skip a player whose dashes exceed the cycle + posCount.
pub fn best_shot_course_on_beliefs(
    b: Body<'_>,
    limit_30m: bool,
    ages: &[u32],
) -> Option<ShotCourse> {
    let Body { state, cfg, me } = b;
    if !is_kickable(b) {
        return None;
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let s = side_sign(p.id.side);
    let goal = Vec2::new(s * HALF_LENGTH, 0.0);
    if limit_30m && p.pos.distance(goal) > 30.0 {
        return None;
    }
    let (b0, vb0) = (state.ball.pos, state.ball.vel);
    let bd = cfg.ball.decay;
    let s_max = cfg.ball.speed_max;
    let rate0 = kick_rate(cfg, ty, p.pos, p.body, b0);
    let a0 = max_kick_accel(cfg, rate0);
    // Targets in the own frame.
    let b0_own = b0 * s;
    let self_own = p.pos * s;
    let inset = |y: f64| (0.6 + 0.042 * Vec2::new(HALF_LENGTH, y).distance(b0_own)).min(1.5);
    let y_lo = -GOAL_HALF_WIDTH + inset(-GOAL_HALF_WIDTH);
    let y_hi = GOAL_HALF_WIDTH - inset(GOAL_HALF_WIDTH);
    let x_own = if self_own.x > HALF_LENGTH - 1.0 && self_own.y.abs() < GOAL_HALF_WIDTH {
        self_own.x + 1.5
    } else {
        HALF_LENGTH
    };
    let goalie = opponents(state, me).find(|o| o.goalie);
    let goalie_angle = goalie.map(|g| (g.pos - b0).angle());
    let mut tables = ReachCache::new();
    // The direction from the kicker to each opponent, for `create_course`'s "ahead of the
    // kicker" test: it depends on the positions only, not on the course, so it is computed once
    // here instead of for every target and speed (players beyond the array are computed there).
    let mut opp_dirs = [0.0f64; SHOT_OPP_DIRS];
    for (d, o) in opp_dirs.iter_mut().zip(&state.players) {
        if o.id.side != p.id.side {
            *d = (o.pos - p.pos).angle();
        }
    }
    let mut best: Option<ShotCourse> = None;
    for i in 0..25 {
        let y_own = y_lo + (y_hi - y_lo) * i as f64 / 24.0;
        let target = Vec2::new(x_own, y_own) * s;
        let mv = target - b0;
        let dist = mv.length();
        let Some(u) = unit(mv) else { continue };
        // The course direction, once per target (not once per speed and again per score).
        let u_angle = u.angle();
        let one_max = max_speed_along(u, vb0, a0, s_max);
        let mut v = ((dist + 5.0) * (1.0 - bd)).max(one_max.max(1.5));
        loop {
            let over = v > s_max - 0.001;
            if over {
                v = s_max;
            }
            let dirs = CourseDirs {
                course: u_angle,
                opponents: &opp_dirs,
            };
            if let Some(mut c) = create_course(b, ages, &mut tables, b0, u, dirs, dist, v) {
                c.index = i;
                c.target = target;
                c.one_kick = v <= one_max + 0.001;
                c.score = score_course(&c, u_angle, goalie_angle, dist, y_own);
                if best.is_none_or(|b| c.score > b.score) {
                    best = Some(c);
                }
                if c.goalie_never_reach && c.opponent_never_reach {
                    break;
                }
            }
            if over {
                break;
            }
            v += 0.3;
        }
    }
    best
}

/// Players whose direction from the kicker [`best_shot_course_on_beliefs`] computes once per
/// call (22: two full teams).
const SHOT_OPP_DIRS: usize = 22;

/// The directions `create_course` tests opponents against: the course's (`u.angle()`) and the
/// kicker's to each player by index (`(o.pos − p.pos).angle()`, for opponents; the first
/// [`SHOT_OPP_DIRS`] players), both computed once per call or target.
#[derive(Clone, Copy)]
struct CourseDirs<'a> {
    course: f64,
    opponents: &'a [f64; SHOT_OPP_DIRS],
}

/// `evaluateCourses` for one course (`u_angle` the course direction).
fn score_course(
    c: &ShotCourse,
    u_angle: f64,
    goalie_angle: Option<f64>,
    dist: f64,
    y_own: f64,
) -> f64 {
    let mut score = 1.0;
    if c.one_kick {
        score += 50.0;
    }
    if c.goalie_never_reach {
        score += 100.0;
    }
    if c.opponent_never_reach {
        score += 100.0;
    }
    if let Some(ga) = goalie_angle {
        let var = if c.goalie_never_reach { 1.0 } else { 100.0 };
        let diff = normalize_angle(u_angle - ga).abs() / DEG;
        score *= 1.0 - (-diff * diff / (2.0 * var)).exp();
    }
    if dist * dist > 64.0 {
        let yd = (y_own.abs() - 4.0).max(0.0);
        let w = GOAL_HALF_WIDTH - 1.5;
        score *= (-yd * yd / (2.0 * w * w)).exp();
    }
    score
}

/// A shot's ball path: from `b0` along the unit vector `u` at first speed `v`, for `steps` cycles.
#[derive(Clone, Copy)]
struct ShotPath {
    b0: Vec2,
    u: Vec2,
    v: f64,
    steps: u32,
}

impl ShotPath {
    /// The ball's position after `1 − decay^c` of the geometric travel (`bdc` = decay^c).
    #[inline]
    fn ball_at(&self, bdc: f64, bd: f64) -> Vec2 {
        self.b0 + self.u * (self.v * (1.0 - bdc) / (1.0 - bd))
    }
}

/// Cycles a player at `at` (its type `ty`, the state `pl`) needs to put the ball at distance
/// `td` in direction `dir` (`(ball − at).angle()`, computed only when the turns are estimated)
/// within `turn_tol`: dashes from the dash table over `dash_dist`, plus
/// turns and one cycle for the turn (`FieldAnalyzer`'s estimate); `None` when the table says more
/// than `c + age` dashes are needed anyway. A player last seen `age > 0` cycles ago is taken to
/// need `unseen_body_turns` turns (its body is not known), unless that is `u32::MAX` (keep the
/// estimate).
#[expect(
    clippy::too_many_arguments,
    reason = "librcsc's estimate takes these inputs one by one"
)]
fn reach_steps(
    cfg: &SimConfig,
    ty: &PlayerType,
    pl: &PlayerState,
    table: &DashTable,
    c: u32,
    td: f64,
    (at, ball): (Vec2, Vec2),
    dash_dist: f64,
    turn_tol: f64,
    age: u32,
    unseen_body_turns: u32,
) -> Option<u32> {
    if table.needs_more_than(dash_dist, c + age) {
        return None;
    }
    let n_dash = table.cycles(dash_dist);
    let n_turn = if age > 0 && unseen_body_turns != u32::MAX {
        unseen_body_turns
    } else {
        let dir = (ball - at).angle();
        predict_turn_cycles(cfg, ty, pl.body, pl.vel.length(), td, dir, turn_tol, true)
    };
    Some(if n_turn == 0 {
        n_dash
    } else {
        n_turn + n_dash + 1
    })
}

/// `createShoot`: the course at first speed `v`, or `None` if an opponent gets there first.
#[expect(
    clippy::too_many_arguments,
    reason = "the course and the directions computed once for it"
)]
fn create_course(
    b: Body<'_>,
    ages: &[u32],
    tables: &mut ReachCache,
    b0: Vec2,
    u: Vec2,
    dirs: CourseDirs<'_>,
    dist: f64,
    v: f64,
) -> Option<ShotCourse> {
    let Body { state, cfg, me } = b;
    let p = &state.players[me];
    let s = side_sign(p.id.side);
    // As in librcsc, a speed too low to ever reach the target (travel length −1) counts as a
    // one-step course, which skips the opponent checks (it happens from more than 50 m out).
    let steps = ball_travel_cycles(v, dist, cfg.ball.decay).map_or(0, |n| n.ceil().max(0.0) as u32);
    let mut c = ShotCourse {
        index: 0,
        target: Vec2::ZERO,
        speed: v,
        ball_steps: steps.max(1),
        one_kick: false,
        goalie_never_reach: true,
        opponent_never_reach: true,
        score: 0.0,
    };
    if steps <= 1 {
        return Some(c);
    }
    let move_angle = dirs.course;
    let path = ShotPath { b0, u, v, steps };
    for (i, o) in state.players.iter().enumerate() {
        if o.id.side == p.id.side || o.tackle_cycles > 0 {
            continue;
        }
        let age = ages.get(i).copied().unwrap_or(0);
        if !o.goalie && age > 10 {
            continue;
        }
        let own = o.pos * s;
        if own.x < HALF_LENGTH - PENALTY_AREA_LENGTH - 30.0
            || own.y.abs() > PENALTY_AREA_WIDTH * 0.5
        {
            continue;
        }
        let to_o = dirs
            .opponents
            .get(i)
            .copied()
            .unwrap_or_else(|| (o.pos - p.pos).angle());
        if normalize_angle(move_angle - to_o).abs() > PI / 2.0 {
            continue;
        }
        let table = &tables.get(cfg, o.player_type).table;
        let reached = if o.goalie {
            goalie_can_catch(b, o, age, table, &path, &mut c)
        } else {
            opponent_can_reach(cfg, o, age, table, &path, &mut c)
        };
        if reached {
            return None;
        }
    }
    Some(c)
}

/// `FieldAnalyzer::estimate_min_reach_cycle`: the first cycle worth testing, or `None` ("never")
/// when the player is more than 1 m behind the ball's start along the course.
#[inline]
fn min_reach_cycle(pos: Vec2, speed_max: f64, b0: Vec2, u: Vec2) -> Option<u32> {
    let rel = pos - b0;
    let along = rel.dot(u);
    let lateral = (rel.x * u.y - rel.y * u.x).abs();
    (along >= -1.0).then(|| ((lateral / speed_max).floor() as u32).max(1))
}

/// `maybeGoalieCatch` for a goalie last seen `age` cycles ago.
fn goalie_can_catch(
    b: Body<'_>,
    g: &PlayerState,
    age: u32,
    table: &DashTable,
    path: &ShotPath,
    course: &mut ShotCourse,
) -> bool {
    let Body { state, cfg, me } = b;
    let gty = ptype(cfg, g);
    let Some(c0) = min_reach_cycle(g.pos, real_speed_max(cfg, gty), path.b0, path.u) else {
        return false;
    };
    let s = side_sign(state.players[me].id.side);
    let noise = g.pos.distance(state.players[me].pos) * 0.02;
    let bd = cfg.ball.decay;
    let gd = gty.player_decay;
    let catch = catchable_area(cfg);
    let (mut bdc, mut gdc) = (bd.powi(c0 as i32), gd.powi(c0 as i32));
    for c in c0..path.steps {
        let ball = path.ball_at(bdc, bd);
        let gi = g.pos + g.vel * ((1.0 - gdc) / (1.0 - gd));
        bdc *= bd;
        gdc *= gd;
        let own = ball * s;
        if own.x > HALF_LENGTH {
            break;
        }
        let in_box = in_their_penalty_area(own);
        let control = if in_box {
            catch
        } else {
            cfg.kickable_area(gty)
        };
        let mut td = gi.distance(ball);
        if in_box {
            td -= noise;
        }
        if td - control - 0.15 < 0.001 {
            return true;
        }
        let mut dash_dist = td;
        if c > 1 {
            dash_dist -= control * 0.9;
            dash_dist *= 0.999;
        }
        // Its body unseen since the last cycle: no turns (`bodyCount() > 1`).
        let turns = if age > 1 { 0 } else { u32::MAX };
        let Some(n_step) = reach_steps(
            cfg,
            gty,
            g,
            table,
            c,
            td,
            (gi, ball),
            dash_dist,
            control + 0.1,
            age,
            turns,
        ) else {
            continue;
        };
        let age = i64::from(age);
        let bonus: i64 = if in_box {
            age.min(5)
        } else {
            (age - 1).clamp(0, 1) - 1
        };
        if (n_step as i64) <= c as i64 + bonus {
            return true;
        }
        if in_box && (n_step as i64) <= c as i64 + age + 1 {
            course.goalie_never_reach = false;
        }
    }
    false
}

/// `opponentCanReach` for a field player last seen `age` cycles ago.
fn opponent_can_reach(
    cfg: &SimConfig,
    o: &PlayerState,
    age: u32,
    table: &DashTable,
    path: &ShotPath,
    course: &mut ShotCourse,
) -> bool {
    let oty = ptype(cfg, o);
    let Some(c0) = min_reach_cycle(o.pos, real_speed_max(cfg, oty), path.b0, path.u) else {
        return false;
    };
    let control = cfg.kickable_area(oty);
    let bd = cfg.ball.decay;
    let od = oty.player_decay;
    let (mut bdc, mut odc) = (bd.powi(c0 as i32), od.powi(c0 as i32));
    let mut maybe = false;
    for c in c0..path.steps {
        let ball = path.ball_at(bdc, bd);
        let oi = o.pos + o.vel * ((1.0 - odc) / (1.0 - od));
        bdc *= bd;
        odc *= od;
        let td = oi.distance(ball);
        if td - control < 0.001 {
            return true;
        }
        let mut dash_dist = td;
        if c > 1 {
            dash_dist -= control * 0.8;
        }
        // Its body unseen (`bodyCount() > 0`): one turn.
        let Some(n_step) = reach_steps(
            cfg,
            oty,
            o,
            table,
            c,
            td,
            (oi, ball),
            dash_dist,
            control,
            age,
            1,
        ) else {
            continue;
        };
        if n_step < c + age.min(1) {
            return true;
        }
        if n_step <= c + age + 1 {
            maybe = true;
        }
    }
    if maybe {
        course.opponent_never_reach = false;
    }
    false
}

/// `KickTable::calc_max_velocity`'s speed: the fastest ball one kick can send toward `target`
/// (0 when the ball is not kickable or cannot be pointed there).
pub fn one_kick_speed(b: Body<'_>, target: Vec2) -> f64 {
    let Body { state, cfg, me } = b;
    if !is_kickable(b) {
        return 0.0;
    }
    let p = &state.players[me];
    let rate = kick_rate(cfg, ptype(cfg, p), p.pos, p.body, state.ball.pos);
    match unit(target - state.ball.pos) {
        Some(u) => max_speed_along(
            u,
            state.ball.vel,
            max_kick_accel(cfg, rate),
            cfg.ball.speed_max,
        ),
        None => 0.0,
    }
}

/// HFO's SHOOT: Body_SmartKick(best course target, speed, 0.99·speed, 3) of
/// [`best_shot_course`] without the 30 m limit. Not kickable: no command, `false`. No course:
/// `turn 0` and `false` (defined behaviour where HFO dereferences an empty list).
pub fn shoot(b: Body<'_>) -> (Command, bool) {
    if !is_kickable(b) {
        return (Command::NoOp, false);
    }
    match best_shot_course(b, false) {
        Some(c) => smart_kick_with(b, c.target, c.speed, 0.99 * c.speed, 3)
            .unwrap_or((Command::Turn { moment: 0.0 }, false)),
        None => (Command::Turn { moment: 0.0 }, false),
    }
}

/// The shot target of a quick heuristic (the placeholder NPCs' fallback): 25 targets between the
/// inset posts, the one with the largest angular clearance from every opponent ahead of `from`,
/// ties to the one nearest the goal centre.
pub fn best_shot_target(state: &MatchState, from: Vec2, my_side_left: bool) -> Vec2 {
    let sign = if my_side_left { 1.0 } else { -1.0 };
    let gx = sign * HALF_LENGTH;
    let inset = |p: Vec2| (0.6 + 0.042 * p.distance(from)).min(1.5);
    let lo = -GOAL_HALF_WIDTH + inset(Vec2::new(gx, -GOAL_HALF_WIDTH));
    let hi = GOAL_HALF_WIDTH - inset(Vec2::new(gx, GOAL_HALF_WIDTH));
    let mut best = (f64::NEG_INFINITY, Vec2::new(gx, 0.0));
    for k in 0..25 {
        let y = lo + (hi - lo) * k as f64 / 24.0;
        let t = Vec2::new(gx, y);
        let dir = (t - from).angle();
        let mut clearance = PI;
        for o in &state.players {
            let is_opp = (o.id.side == Side::Right) == my_side_left;
            if !is_opp || (o.pos.x - from.x) * sign < -1.0 {
                continue;
            }
            let c = normalize_angle((o.pos - from).angle() - dir).abs();
            clearance = clearance.min(c);
        }
        let score = clearance - 1e-3 * y.abs();
        if score > best.0 {
            best = (score, t);
        }
    }
    best.1
}

// ---------------------------------------------------------------------------------------------
// DRIBBLE: HFO's short-dribble generator; DRIBBLE_TO: Body_Dribble2008
// ---------------------------------------------------------------------------------------------
