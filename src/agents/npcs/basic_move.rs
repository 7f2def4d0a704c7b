//! agent2d's `Bhv_BasicMove`: what every field player of HFO's base team does without the ball.
//!
//! # How it works
//! HFO's field roles (`RoleCenterBack`, `RoleSideBack`, `RoleCenterForward`, …; HFO `src/role_*.cpp`)
//! all play `Bhv_BasicMove` when the ball is not theirs to kick (`src/bhv_basic_move.cpp`):
//! 1. **Tackle** (`Bhv_BasicTackle(0.8, 80)`, `src/bhv_basic_tackle.cpp`): when the tackle
//!    succeeds with probability ≥ 0.8 and it is needed — an opponent can kick the ball, the ball
//!    is heading into our goal, or the opponents reach the ball more than 3 cycles before us and
//!    our teammates. The direction is the v14 tackle generator's aim in simplified form: away from
//!    our goal, toward the nearer touchline (`npc.md` §2.8).
//! 2. **Intercept** (`Body_Intercept2009`) when no teammate can kick the ball and this player
//!    reaches it within 3 cycles, or no later than every teammate and less than 3 cycles after the
//!    fastest opponent. librcsc's `doKickableOpponentCheck` comes first: with an opponent on the
//!    ball within 2 m, and this player's next position nearer our goal than the opponent's, charge
//!    the opponent's next position.
//! 3. **Home position** otherwise: `Strategy::getPosition`, the [`formation`] at the focus point
//!    (the ball after min(self, teammate, opponent reach) cycles), clipped by the offside line
//!    (`Strategy::updatePosition`: `max(offside line, the teammates' trap point) − 1`); go there with
//!    `Body_GoToPoint` at `Strategy::get_normal_dash_power` with threshold max(1, 0.1 · ball
//!    distance), else `Body_TurnToBall`.
//!
//! Reach cycles are librcsc's intercept table ([`Reach::of`], HFO's fork): the player's own
//! from its self-intercept table, the others' from `PlayerIntercept::predict`
//! ([`player_reach_cycle`]), after the world model's opponent control effect
//! ([`opponent_control_effect`]). librcsc's line estimates keep memory between
//! cycles (the offside line moves at most 1 m a cycle back): ours are recomputed each cycle from
//! the positions (approximated); the defense line keeps the formula of
//! `WorldModel::updateOurDefenseLine` without the velocity adjustments.

use crate::agents::npcs::formation;
use crate::sim::Command;
use crate::sim::Vec2Ext;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, Side, Vec2, normalize_angle};
use crate::skills;

/// The intercept-table summary a field player decides on (librcsc `InterceptTable`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reach {
    /// This player's reach cycles.
    pub self_min: u32,
    /// The fastest teammate's (for a field player its goalie is not counted, as librcsc keeps
    /// the goalie's apart; 0 when a teammate can kick the ball).
    pub mate_min: u32,
    /// The fastest opponent's.
    pub opp_min: u32,
    /// A teammate can kick the ball now.
    pub mate_kickable: bool,
    /// An opponent can kick the ball now.
    pub opp_kickable: bool,
}

impl Reach {
    /// Nobody reaches the ball (1000 cycles) and nobody can kick it: the start of a table.
    pub fn nobody() -> Reach {
        Reach {
            self_min: 1000,
            mate_min: 1000,
            opp_min: 1000,
            mate_kickable: false,
            opp_kickable: false,
        }
    }

    /// librcsc's intercept table for player `me` (HFO's fork, `InterceptTable::update`), on
    /// the state as `me` believes it (`ages[i]`: player `i` last seen that many cycles ago, as
    /// in [`exist_kickable_opponent`]; empty for the full state):
    /// - `predictSelf`: 0 when the ball is kickable, else the first reachable cycle of the
    ///   self-intercept table ([`skills::InterceptTable::first_step`], goalie mode for a goalie);
    /// - `predictTeammate`: 0 when a teammate can kick the ball ([`exist_kickable_teammate`]),
    ///   else the fastest of [`player_reach_cycle`] over the teammates seen within 10 cycles,
    ///   the goalie left out (librcsc keeps its cycle apart);
    /// - `predictOpponent`: 0 when an opponent can kick it ([`exist_kickable_opponent`]), else
    ///   the fastest over the opponents seen within 15 cycles (each with its distance from `me`).
    ///
    /// The reach cycles are computed over the ball cache ([`ball_cache`]); `reach` keeps the
    /// player types' estimates between calls.
    pub fn of(
        state: &MatchState,
        ages: &[u32],
        cfg: &SimConfig,
        me: usize,
        reach: &mut skills::ReachCache,
    ) -> Reach {
        let p = &state.players[me];
        let (ball, bv) = (state.ball.pos, state.ball.vel);
        let age = |i: usize| ages.get(i).copied().unwrap_or(0);
        let b = skills::Body::new(state, cfg, me);
        let mut r = Reach::nobody();
        r.mate_kickable = exist_kickable_teammate(state, ages, cfg, me);
        r.opp_kickable = exist_kickable_opponent(state, ages, cfg, me);
        r.self_min = if skills::is_kickable(b) {
            0
        } else {
            skills::InterceptTable::first_step(b, p.goalie).map_or(1000, |e| e.cycle)
        };
        let mut balls = [Vec2::ZERO; 31];
        let n_balls = ball_cache(ball, bv, cfg.ball.decay, &mut balls);
        // The others nearest the ball first; a player whose floor (below) cannot beat its
        // team's minimum so far is not computed, so the minima are those of all players.
        let mut order = [(0.0f64, 0usize); 22];
        let mut n_order = 0;
        for (i, o) in state.players.iter().enumerate() {
            let mate = o.id.side == p.id.side;
            let skip = if mate {
                r.mate_kickable || o.goalie || age(i) >= 10
            } else {
                r.opp_kickable || age(i) >= 15
            };
            if i == me || skip {
                continue;
            }
            if n_order < order.len() {
                order[n_order] = (o.pos.distance(ball), i);
                n_order += 1;
            }
        }
        order[..n_order].sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, i) in &order[..n_order] {
            let o = &state.players[i];
            let mate = o.id.side == p.id.side;
            let min = if mate { r.mate_min } else { r.opp_min };
            let est = reach.get(cfg, o.player_type);
            // `player_reach_cycle` answers no cycle before its first searched one, and beyond
            // the cache at least the cache's length.
            let floor = first_search_cycle(est, o, o.pos, &balls[..n_balls], bv, age(i));
            if floor.min(n_balls as u32) >= min {
                continue;
            }
            let n = player_reach_cycle(
                cfg,
                est,
                o,
                o.pos,
                o.vel,
                o.body,
                &balls[..n_balls],
                bv,
                (!mate).then(|| o.pos.distance(p.pos)),
                age(i),
            );
            if mate {
                r.mate_min = r.mate_min.min(n);
            } else {
                r.opp_min = r.opp_min.min(n);
            }
        }
        if r.mate_kickable {
            r.mate_min = 0;
        }
        if r.opp_kickable {
            r.opp_min = 0;
        }
        r
    }
}

/// +1 for the left team, −1 for the right: multiplying a global point by it gives the team's own
/// frame (librcsc's world model, own goal at x = −52.5), and back.
fn frame(side: Side) -> f64 {
    if side == Side::Left { 1.0 } else { -1.0 }
}

/// `Bhv_BasicMove`, with the hysteresis of `Strategy::get_normal_dash_power` (recover mode).
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct BasicMove {
    recover_mode: bool,
    /// The reach estimates of the players' types (derived from the config, not saved).
    #[serde(skip)]
    estimates: skills::ReachCache,
}

impl BasicMove {
    /// The command for this cycle (the player does not have the ball); `ages` as in
    /// [`Reach::of`].
    pub fn command(
        &mut self,
        state: &MatchState,
        ages: &[u32],
        cfg: &SimConfig,
        me: usize,
    ) -> Command {
        let r = Reach::of(state, ages, cfg, me, &mut self.estimates);
        if let Some(c) = basic_tackle(state, cfg, me, &r) {
            return c;
        }
        if !r.mate_kickable
            && (r.self_min <= 3 || (r.self_min <= r.mate_min && r.self_min < r.opp_min + 3))
        {
            if let Some(c) = charge_kickable_opponent(state, cfg, me, &r) {
                return c;
            }
            if let Some(c) = skills::intercept(skills::Body::new(state, cfg, me)) {
                return c;
            }
        }
        let target = home_position(state, cfg, me, &r);
        let power = self.normal_dash_power(state, cfg, me, &r);
        let p = &state.players[me];
        let ball = state.ball.pos;
        let thr = (0.1 * p.pos.distance(ball)).max(1.0);
        skills::go_to_point(skills::Body::new(state, cfg, me), target, thr, power)
            .unwrap_or_else(|| turn_to_ball(state, cfg, me))
    }

    /// `Strategy::get_normal_dash_power`: full power when behind our defense line with the ball
    /// near it, `stamina_inc·recovery − 25` in recover mode (entered below half stamina, left
    /// above 70 %), 1.1·inc near a teammate on the ball, full power in the offside area, else
    /// 1.7·inc (76.5 for a fresh default player). (The "opponent ball far upfield" branch needs
    /// the ball beyond x = 25 in the own frame and more than 10 m ahead; it is kept.)
    fn normal_dash_power(
        &mut self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        r: &Reach,
    ) -> f64 {
        let p = &state.players[me];
        let ty = &cfg.player_types[p.player_type];
        let max = cfg.dash.max_dash_power;
        let st = &cfg.stamina;
        if p.stamina < st.stamina_max * 0.5 {
            self.recover_mode = true;
        } else if p.stamina > st.stamina_max * 0.7 {
            self.recover_mode = false;
        }
        let s = frame(p.id.side);
        let me_x = p.pos.x * s;
        let ball = state.ball.pos * s;
        let inc = ty.stamina_inc_max * p.recovery;
        let line = our_defense_line(state, me);
        if line > me_x && ball.x < line + 20.0 {
            max
        } else if self.recover_mode {
            (inc - 25.0).max(0.0)
        } else if r.mate_kickable && state.ball.pos.distance(p.pos) < 20.0 {
            (inc * 1.1).min(max)
        } else if me_x > offside_line(state, me) {
            max
        } else if ball.x > 25.0
            && ball.x > me_x + 10.0
            && r.self_min + 6 < r.opp_min
            && r.mate_min + 6 < r.opp_min
        {
            (inc * 0.5).clamp(max * 0.1, max)
        } else {
            (inc * 1.7).min(max)
        }
    }
}

/// `Body_TurnToBall`: face the ball's next position.
pub fn turn_to_ball(state: &MatchState, cfg: &SimConfig, me: usize) -> Command {
    let p = &state.players[me];
    let next = state.ball.pos + state.ball.vel;
    let face = normalize_angle((next - p.pos).angle() - p.body).to_degrees();
    Command::Turn {
        moment: skills::turn_moment_for(p, &cfg.player_types[p.player_type], face),
    }
}

/// `WorldModel::updateOurDefenseLine` (own frame): the second-smallest x of our players (from 0),
/// or the ball's x if the ball is behind it.
fn our_defense_line(state: &MatchState, me: usize) -> f64 {
    let side = state.players[me].id.side;
    let s = frame(side);
    let (mut first, mut second) = (0.0f64, 0.0f64);
    for o in state.players.iter().filter(|o| o.id.side == side) {
        let x = o.pos.x * s;
        if x < second {
            second = x;
            if second < first {
                std::mem::swap(&mut first, &mut second);
            }
        }
    }
    second.min(state.ball.pos.x * s)
}

/// `WorldModel::updateTheirDefenseLine` / `updateOffsideLine` (own frame): the second-largest x of
/// the opponents (from 0), at least 0, and at least the ball's next x.
pub fn offside_line(state: &MatchState, me: usize) -> f64 {
    let side = state.players[me].id.side;
    let s = frame(side);
    let (mut first, mut second) = (0.0f64, 0.0f64);
    for o in state.players.iter().filter(|o| o.id.side != side) {
        let x = o.pos.x * s;
        if x > second {
            second = x;
            if second > first {
                std::mem::swap(&mut first, &mut second);
            }
        }
    }
    second
        .max(0.0)
        .max((state.ball.pos.x + state.ball.vel.x) * s)
}

/// `Strategy::getPosition` for player `me` (global frame): the formation's home position at the
/// focus point, clipped to `max(offside line, teammates' trap x) − 1`.
pub fn home_position(state: &MatchState, cfg: &SimConfig, me: usize, r: &Reach) -> Vec2 {
    let p = &state.players[me];
    let s = frame(p.id.side);
    let step = r.self_min.min(r.mate_min).min(r.opp_min);
    let decay = cfg.ball.decay;
    let focus = formation::focus_point(state.ball.pos, state.ball.vel, decay, step) * s;
    let mut home = formation::home_position(p.id.unum, focus).unwrap_or(p.pos * s);
    let mut max_x = offside_line(state, me);
    if r.mate_min < 50 {
        let trap = formation::focus_point(state.ball.pos, state.ball.vel, decay, r.mate_min) * s;
        max_x = max_x.max(trap.x);
    }
    home.x = home.x.min(max_x - 1.0);
    home * s
}

/// `Bhv_BasicTackle(0.8, 80)` (see the module doc). `None` when it does not tackle.
pub fn basic_tackle(state: &MatchState, cfg: &SimConfig, me: usize, r: &Reach) -> Option<Command> {
    let p = &state.players[me];
    let s = frame(p.id.side);
    let ball = state.ball.pos;
    let rel = (ball - p.pos).rotate(Vec2::from_angle(-p.body));
    let t = &cfg.tackle;
    let back = t.tackle_back_dist;
    let fail_x = if rel.x > 0.0 {
        rel.x / t.tackle_dist
    } else if back > 0.0 {
        -rel.x / back
    } else {
        return None;
    };
    let fail =
        fail_x.powf(t.tackle_exponent) + (rel.y.abs() / t.tackle_width).powf(t.tackle_exponent);
    if 1.0 - fail < 0.8 {
        return None;
    }
    // Where the ball goes without a tackle: into our goal?
    let reach_pt = formation::focus_point(ball, state.ball.vel, cfg.ball.decay, r.self_min) * s;
    let into_goal = reach_pt.x < -52.5 && {
        let (b, v) = (ball * s, state.ball.vel * s);
        v.x < 0.0 && (b.y + v.y * (-52.5 - b.x) / v.x).abs() < 7.01 + 1.0
    };
    let needed =
        r.opp_kickable || into_goal || (r.opp_min + 3 < r.self_min && r.opp_min + 3 < r.mate_min);
    if !needed {
        return None;
    }
    Some(Command::Tackle {
        dir: best_tackle_dir(state, cfg, me, r),
    })
}

/// The v14 `TackleGenerator` (HFO `src/chain_action/tackle_generator.cpp`), without fouls: of 40
/// directions relative to the body (−180° + 9°·k), the server's tackle acceleration
/// (`(max_back + (max − max_back)·(1 − |dir|/180))·tackle_power_rate·(1 − 0.5·|ball angle|/180)`)
/// added to the ball's velocity (plus a 2.0 push toward our goal for an opponent's kick when an
/// opponent can kick within 18 m of our goal), capped at the ball's speed maximum, each scored
/// as `TackleGenerator::evaluate`: a ball ending in their goal 10⁶·speed·y rates; one ending in
/// ours −10⁴·(closeness to the posts) + 10⁴·slowness; otherwise
/// 10⁴·(angle away from our goal, σ 40°)·(nearness of the final point to a touchline,
/// σ 0.7·34 m)·(opponents' reach, σ 30 cycles), the final point being where the ball is when an
/// opponent reaches it, cut at the pitch edge. Returns the best direction, degrees.
fn best_tackle_dir(state: &MatchState, cfg: &SimConfig, me: usize, r: &Reach) -> f64 {
    let p = &state.players[me];
    let side = p.id.side;
    let s = frame(side);
    let t = &cfg.tackle;
    let ball = state.ball.pos;
    let decay = cfg.ball.decay;
    let rel = normalize_angle((ball - p.pos).angle() - p.body)
        .abs()
        .to_degrees();
    let our_goal = Vec2::new(-52.5 * s, 0.0);
    let their_goal = Vec2::new(52.5 * s, 0.0);
    let push = if r.opp_kickable && ball.distance(our_goal) < 18.0 {
        (our_goal - ball).normalize_or_zero() * 2.0
    } else {
        Vec2::ZERO
    };
    let gauss = |x: f64, sigma: f64| (-(x * x) / (2.0 * sigma * sigma)).exp();
    let mut best = (f64::NEG_INFINITY, 0.0);
    for k in 0..40 {
        let dir = -180.0 + 9.0 * k as f64;
        let eff = (t.max_back_tackle_power
            + (t.max_tackle_power - t.max_back_tackle_power) * (1.0 - dir.abs() / 180.0))
            * t.tackle_power_rate
            * (1.0 - 0.5 * rel / 180.0);
        let mut v = state.ball.vel + Vec2::from_angle(p.body + dir.to_radians()) * eff + push;
        let speed = v.length();
        if speed > cfg.ball.speed_max {
            v *= cfg.ball.speed_max / speed;
        }
        let speed = v.length();
        let end = skills::inertia_final_point(ball, v, decay);
        let cross_y = |gx: f64| (v.x.abs() > 1e-9).then(|| ball.y + v.y * (gx - ball.x) / v.x);
        let score = if end.x * s > 52.5
            && ball.distance(their_goal) < 20.0
            && let Some(y) = cross_y(52.5 * s).filter(|y| y.abs() < 7.01)
        {
            1.0e6 * (1.0 - gauss(speed, 1.5)) * gauss(y.abs(), 14.02)
        } else if end.x * s < -52.5
            && let Some(y) = cross_y(-52.5 * s).filter(|y| y.abs() < 7.01 + 1.0)
        {
            -1.0e4 * gauss(y.abs() - 7.01, 7.01) + 1.0e4 * gauss(speed, 1.5)
        } else {
            let opp_step = state
                .players
                .iter()
                .filter(|o| o.id.side != side)
                .map(|o| {
                    let ka = cfg.kickable_area(&cfg.player_types[o.player_type]);
                    reach_ball(o.pos, o.vel, o.body, ball, v, ka, cfg)
                })
                .min()
                .unwrap_or(1000);
            let mut fin = formation::focus_point(ball, v, decay, opp_step);
            // Cut at the pitch edge.
            let mut k = 1.0f64;
            let d = fin - ball;
            if fin.x.abs() > 52.5 && d.x.abs() > 1e-9 {
                k = k.min(((52.5 * fin.x.signum()) - ball.x) / d.x);
            }
            if fin.y.abs() > 34.0 && d.y.abs() > 1e-9 {
                k = k.min(((34.0 * fin.y.signum()) - ball.y) / d.y);
            }
            fin = ball + d * k.clamp(0.0, 1.0);
            let goal_diff = normalize_angle((our_goal - ball).angle() - v.angle())
                .abs()
                .to_degrees();
            let y_rate = if fin.y.abs() > 34.0 - 0.1 {
                1.0
            } else {
                gauss(fin.y.abs() - 34.0, 34.0 * 0.7)
            };
            let opp_rate = 1.0 - gauss(opp_step as f64, 30.0);
            1.0e4 * (1.0 - gauss(goal_diff, 40.0)) * y_rate * opp_rate
        };
        if score > best.0 {
            best = (score, dir);
        }
    }
    best.1
}

/// `Body_Intercept2009::doKickableOpponentCheck`: with the ball within 2 m and an opponent on it
/// within 2 m of the ball, whose next position is farther from our goal than this player's next
/// position, go to the opponent's next position (`Body_GoToPoint`, threshold 0.1, power 100).
pub(crate) fn charge_kickable_opponent(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    r: &Reach,
) -> Option<Command> {
    let p = &state.players[me];
    let ball = state.ball.pos;
    if !r.opp_kickable || p.pos.distance(ball) >= 2.0 {
        return None;
    }
    let side = p.id.side;
    let opp = state
        .players
        .iter()
        .filter(|o| o.id.side != side)
        .min_by(|a, b| a.pos.distance(ball).total_cmp(&b.pos.distance(ball)))?;
    if opp.pos.distance(ball) >= 2.0 {
        return None;
    }
    let goal = Vec2::new(-52.5 * frame(side), 0.0);
    let attack = opp.pos + opp.vel;
    let my_next = p.pos + p.vel;
    if attack.distance(goal) <= my_next.distance(goal) {
        return None;
    }
    let mut g = skills::GoToPoint::new(attack, 0.1, 100.0);
    g.cycles = 1;
    // librcsc reports the charge as done even when the go-to sends its dummy `turn 0`.
    Some(
        g.command(skills::Body::new(state, cfg, me))
            .unwrap_or(Command::Turn { moment: 0.0 }),
    )
}

/// librcsc's `InterceptTable::createBallCache` (HFO's fork): the ball now and after each cycle of
/// free motion, up to 30, stopping once it has (nearly) stopped after 5 cycles or left the pitch
/// by 5 m. Returns the number of points written to `out`.
pub fn ball_cache(pos: Vec2, vel: Vec2, decay: f64, out: &mut [Vec2; 31]) -> usize {
    let (mut b, mut v) = (pos, vel);
    out[0] = b;
    let mut n = 1;
    for i in 1..=30 {
        b += v;
        v *= decay;
        out[n] = b;
        n += 1;
        if (i >= 5 && v.length_squared() < 0.01 * 0.01) || b.x.abs() > 57.5 || b.y.abs() > 39.0 {
            break;
        }
    }
    n
}

/// librcsc's `PlayerIntercept::predict` (HFO's fork, `rcsc/player/player_intercept.cpp`): the
/// first cycle of the ball cache `balls` at which
/// the player at `pos` (velocity `vel`, body `body`) can have the ball within its control area
/// (the catchable area for a goalie with the ball in its penalty area, else the kickable area).
/// It starts at the player's distance from the ball's line over `realSpeedMax` (plus a tackle's
/// remaining cycles − 2); each cycle it turns at most once (when the ball, seen from its inertia
/// point, is more than max(12°, asin(control / distance)) off its body, or off its back within
/// 5 m) and then needs `cyclesToReachDistance` of the distance left from its inertia point.
/// Beyond the cache, `predictFinal`: the ball's resting point, reached after the cache's length
/// at the earliest (an opponent's dash shortened by 3 % of `opponent_dist`, its distance from the
/// observer). `p` gives the player's type, goalie flag and tackle; `pos`, `vel` and `body` are
/// in the observer's frame. A player last seen `pos_count` cycles ago may be that much nearer:
/// its first cycle and its top-speed cut move by `pos_count`, and its dashes are cut by
/// `pos_count` less its turn, at most 1 for an opponent (librcsc's min(6, ball seen count + 1)
/// with the ball seen this cycle) and 0 for a teammate (min(1, ball seen count)), beyond the
/// cache at most 10 and 1.
#[expect(
    clippy::too_many_arguments,
    reason = "PlayerIntercept::predict reads these of the player"
)]
pub fn player_reach_cycle(
    cfg: &SimConfig,
    est: &skills::ReachEstimate,
    p: &crate::sim::state::PlayerState,
    pos: Vec2,
    vel: Vec2,
    body: f64,
    balls: &[Vec2],
    ball_vel: Vec2,
    opponent_dist: Option<f64>,
    pos_count: u32,
) -> u32 {
    let ty = &cfg.player_types[p.player_type];
    let decay = ty.player_decay;
    let rsm = est.real_speed_max;
    let tackle_penalty = p.tackle_cycles.saturating_sub(2);
    let control_at = |b: Vec2| {
        if p.goalie
            && b.x.abs() > 52.5 - 16.5
            && b.y.abs() < crate::sim::field::PENALTY_AREA_WIDTH * 0.5
        {
            skills::catchable_area(cfg)
        } else {
            cfg.kickable_area(ty)
        }
    };
    let turns = |n: u32, b: Vec2, control: f64| -> u32 {
        let rel = b - skills::inertia_point(pos, vel, decay, n);
        let dist = rel.length();
        let margin = if control < dist {
            (control / dist).asin().to_degrees()
        } else {
            180.0
        }
        .max(12.0);
        let mut diff = normalize_angle(rel.y.atan2(rel.x) - body)
            .abs()
            .to_degrees();
        if dist < 5.0 && diff > 90.0 {
            diff = 180.0 - diff;
        }
        u32::from(diff > margin)
    };
    let min_cycle = first_search_cycle(est, p, pos, balls, ball_vel, pos_count);
    let (near_cap, final_cap) = if opponent_dist.is_some() {
        (1, 10)
    } else {
        (0, 1)
    };
    let unseen = |n_turn: u32, cap: u32| pos_count.saturating_sub(n_turn).min(cap);
    for (n, &b) in balls.iter().enumerate().skip(min_cycle as usize) {
        let n = n as u32;
        let control = control_at(b);
        if control + rsm * f64::from(n + pos_count) + 0.5 < pos.distance(b) {
            continue;
        }
        let n_turn = turns(n, b, control);
        if n < n_turn {
            continue;
        }
        let left = b.distance(skills::inertia_point(pos, vel, decay, n)) - control;
        if left < 0.0 {
            return n;
        }
        if (est.dash_cycles(left) + tackle_penalty).saturating_sub(unseen(n_turn, near_cap))
            <= n - n_turn
        {
            return n;
        }
    }
    // `predictFinal`.
    let b = *balls.last().unwrap_or(&pos);
    let ball_step = balls.len() as u32;
    let control = control_at(b);
    let n_turn = turns(100, b, control);
    let mut dash = skills::inertia_point(pos, vel, decay, 100).distance(b) - control;
    if let Some(d) = opponent_dist {
        dash -= d * 0.03;
    }
    if dash < 0.0 {
        return ball_step;
    }
    let n_dash = est
        .dash_cycles(dash)
        .saturating_sub(unseen(n_turn, final_cap));
    ball_step.max(n_turn + n_dash.max(1))
}

/// The first cycle [`player_reach_cycle`] examines: the player's distance from the ball's line
/// over `realSpeedMax`, plus a tackle's remaining cycles − 2, less `pos_count`.
fn first_search_cycle(
    est: &skills::ReachEstimate,
    p: &crate::sim::state::PlayerState,
    pos: Vec2,
    balls: &[Vec2],
    ball_vel: Vec2,
    pos_count: u32,
) -> u32 {
    let along = Vec2::from_angle(-ball_vel.y.atan2(ball_vel.x));
    let rel = (pos - balls[0]).rotate(along);
    ((rel.y.abs() / est.real_speed_max).floor() as u32 + p.tackle_cycles.saturating_sub(2))
        .saturating_sub(pos_count)
}

/// librcsc's `WorldModel::existKickableOpponent` (`updatePlayerStateCache`, HFO's fork): the
/// opponent nearest the ball — skipping tackling ones and those seen more than one cycle after
/// the ball (`posCount > ball posCount + 1`; the ball's count is taken as 0, so an opponent last
/// seen two or more cycles ago, `ages`) — can kick it, with the observer's errors as a margin:
/// its distance from the ball is below its kickable area plus min(0.25, 0.02 · the ball's
/// distance from `me`) plus min(0.25, 0.02 · its own distance from `me`). Only that nearest one
/// is checked. `ages` as in [`crate::agents::npcs::Attacker::command_on_beliefs`].
pub fn exist_kickable_opponent(
    state: &MatchState,
    ages: &[u32],
    cfg: &SimConfig,
    me: usize,
) -> bool {
    let p = &state.players[me];
    let ball = state.ball.pos;
    nearest_to_ball(state, ages, me, false).is_some_and(|o| {
        let ka = cfg.kickable_area(&cfg.player_types[o.player_type]);
        let margin =
            (0.02 * ball.distance(p.pos)).min(0.25) + (0.02 * o.pos.distance(p.pos)).min(0.25);
        o.pos.distance(ball) < ka + margin
    })
}

/// librcsc's `WorldModel::existKickableTeammate` (`updatePlayerStateCache`): the teammate nearest
/// the ball — skipping tackling ones and those seen two or more cycles ago (`ages`) — has it
/// strictly within its kickable area (no margin for teammates).
pub fn exist_kickable_teammate(
    state: &MatchState,
    ages: &[u32],
    cfg: &SimConfig,
    me: usize,
) -> bool {
    let ball = state.ball.pos;
    nearest_to_ball(state, ages, me, true)
        .is_some_and(|o| o.pos.distance(ball) < cfg.kickable_area(&cfg.player_types[o.player_type]))
}

/// The teammate (`mates`) or opponent of `me` nearest the ball that librcsc's kickable tests
/// look at: not tackling, and seen at most one cycle ago (`ages`, as in
/// [`exist_kickable_opponent`]).
fn nearest_to_ball<'a>(
    state: &'a MatchState,
    ages: &[u32],
    me: usize,
    mates: bool,
) -> Option<&'a crate::sim::state::PlayerState> {
    let side = state.players[me].id.side;
    let ball = state.ball.pos;
    state
        .players
        .iter()
        .enumerate()
        .filter(|&(i, o)| {
            i != me
                && (o.id.side == side) == mates
                && o.tackle_cycles == 0
                && ages.get(i).copied().unwrap_or(0) <= 1
        })
        .map(|(_, o)| o)
        .min_by(|a, b| a.pos.distance(ball).total_cmp(&b.pos.distance(ball)))
}

/// librcsc's opponent control effect (`WorldModel::updateJustBeforeDecision`, "2008-04-18"):
/// when an opponent can kick the ball ([`exist_kickable_opponent`]) and `me` cannot, the world
/// model sets the ball's velocity to zero before the intercept table and every decision of the
/// cycle. Returns the state to decide on: `state` itself, or a copy with the ball at rest made
/// in `scratch` (reused from cycle to cycle, so no allocation once it has held a state).
pub fn opponent_control_effect<'a>(
    state: &'a MatchState,
    ages: &[u32],
    cfg: &SimConfig,
    me: usize,
    scratch: &'a mut Option<MatchState>,
) -> &'a MatchState {
    if state.ball.vel == Vec2::ZERO
        || skills::is_kickable(skills::Body::new(state, cfg, me))
        || !exist_kickable_opponent(state, ages, cfg, me)
    {
        return state;
    }
    let s = match scratch {
        Some(s) => {
            s.clone_from(state);
            s
        }
        None => scratch.insert(state.clone()),
    };
    s.ball.vel = Vec2::ZERO;
    s
}

/// agent2d's `SamplePlayer::doForceKick` (HFO `src/sample_player.cpp`), checked in `doPreprocess`
/// before the role decides: a field player with the ball kickable while an opponent can kick it
/// too kicks it away at once, one kick (`Body_KickOneStep`) toward the opponents' goal centre at
/// `ball_speed_max` — toward (45, 0) in its own frame when it stands beyond x = 36 wide of
/// |y| = 10. `None` otherwise (play not on, a goalie, the ball not contested). "An opponent can
/// kick it" is the world model's [`exist_kickable_opponent`] (`ages` as there).
pub fn force_kick(state: &MatchState, ages: &[u32], cfg: &SimConfig, me: usize) -> Option<Command> {
    let b = skills::Body::new(state, cfg, me);
    let p = b.player();
    if !state.play_mode.is_live()
        || p.goalie
        || !skills::is_kickable(b)
        || !exist_kickable_opponent(state, ages, cfg, me)
    {
        return None;
    }
    let s = frame(p.id.side);
    let own = p.pos * s;
    let goal_x = if own.x > 36.0 && own.y.abs() > 10.0 {
        45.0
    } else {
        52.5
    };
    let target = Vec2::new(goal_x * s, 0.0);
    let dir = (target - state.ball.pos).normalize_or_zero();
    Some(skills::kick_for_velocity(b, dir * cfg.ball.speed_max).0)
}

/// First cycle (≤ 30) at which a player can have the ball within `r`, turning (each turn at most
/// 180/(1 + 5·speed) degrees) then dashing at full speed from its current motion; 1000 if never.
/// A stand-in now used only by the simplified tackle's aim (librcsc's `TackleGenerator` has its
/// own `predictOpponentReachStep`); the intercept table is [`Reach::of`].
pub fn reach_ball(
    pos: Vec2,
    vel: Vec2,
    body: f64,
    ball: Vec2,
    ball_vel: Vec2,
    r: f64,
    cfg: &SimConfig,
) -> u32 {
    let ty = &cfg.player_types[0];
    let decay = ty.player_decay;
    let u_inf = 100.0 * ty.dash_power_rate / (1.0 - decay);
    // Distance covered by k full dashes from rest, k = 0..=30 (built as the loop goes).
    let mut covered = [0.0f64; 31];
    let mut decay_k = 1.0;
    let (mut b, mut bv) = (ball, ball_vel);
    let (mut me, mut mv) = (pos, vel);
    let speed0 = vel.length();
    let ball_at_rest = ball_vel == Vec2::ZERO;
    let mut need_at_rest: Option<f64> = None;
    for n in 0..=30u32 {
        if n > 0 {
            b += bv;
            bv *= 0.94;
            me += mv;
            mv *= decay;
            decay_k *= decay;
        }
        covered[n as usize] = u_inf * (n as f64 - decay * (1.0 - decay_k) / (1.0 - decay));
        let d = me.distance(b);
        if d <= r {
            return n;
        }
        // Turning first only shortens the dash: if n dashes cannot cover the gap, nothing can.
        if covered[n as usize] < d - r {
            continue;
        }
        // At most 3 turns are counted below, so if n − 3 dashes cover the gap the answer is n
        // whatever the angle (the same result, without the trigonometry).
        if n >= 3 && covered[(n - 3) as usize] >= d - r {
            return n;
        }
        // A ball at rest stays where it is, so its bearing from `pos` is computed once.
        let need = if ball_at_rest {
            *need_at_rest
                .get_or_insert_with(|| normalize_angle((b - pos).angle() - body).abs().to_degrees())
        } else {
            normalize_angle((b - pos).angle() - body).abs().to_degrees()
        };
        let thr = 15f64.max((r / d).min(1.0).asin().to_degrees());
        let mut turns = 0;
        let mut left = need;
        let mut speed = speed0;
        while left > thr && turns < 3 {
            left -= 180.0 / (1.0 + ty.inertia_moment * speed);
            speed *= decay;
            turns += 1;
        }
        if turns > n {
            continue;
        }
        if covered[(n - turns) as usize] >= d - r {
            return n;
        }
    }
    1000
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::state::{PlayerId, PlayerState};

    /// One attacker (`me`, left) 10 m from the ball and two defenders near it.
    fn contest(near: f64, far: f64) -> MatchState {
        let cfg = SimConfig::default();
        let ball = Vec2::new(30.0, 0.0);
        let at =
            |side, unum, pos| PlayerState::new(PlayerId { side, unum }, false, pos, &cfg.stamina);
        let players = vec![
            at(Side::Left, 1, Vec2::new(20.0, 0.0)),
            at(Side::Right, 2, ball + Vec2::new(0.0, near)),
            at(Side::Right, 3, ball + Vec2::new(0.0, -far)),
        ];
        MatchState::play_on(players, ball, Vec2::new(1.0, 0.5))
    }

    /// librcsc's kickable-opponent test: kickable area 1.085 plus min(0.25, 0.02 · 10 m) for the
    /// ball's distance from the observer and min(0.25, 0.02 · d) for the opponent's, so an
    /// opponent 1.25 m from the ball (≈ 10.08 m from the observer: margin 0.2 + 0.2016) counts,
    /// one 1.5 m away does not; only the nearest opponent is tested, and a tackling one is
    /// skipped (then the next nearest decides), as is one seen two cycles after the ball.
    #[test]
    fn the_kickable_opponent_test_has_the_observers_margins_and_checks_the_nearest() {
        let cfg = SimConfig::default();
        assert!(exist_kickable_opponent(&contest(1.25, 5.0), &[], &cfg, 0));
        assert!(!exist_kickable_opponent(&contest(1.5, 5.0), &[], &cfg, 0));
        let mut s = contest(1.25, 1.3);
        s.players[1].tackle_cycles = 3;
        assert!(
            exist_kickable_opponent(&s, &[], &cfg, 0),
            "the next nearest (1.3 m) counts"
        );
        s.players[2].pos = s.ball.pos + Vec2::new(0.0, -2.0);
        assert!(!exist_kickable_opponent(&s, &[], &cfg, 0));
        assert!(!exist_kickable_opponent(
            &contest(1.25, 5.0),
            &[0, 2, 0],
            &cfg,
            0
        ));
    }

    /// The control effect rests the ball for a player that cannot kick it, and changes nothing
    /// for one that can or when no opponent can.
    #[test]
    fn an_opponent_on_the_ball_rests_it_in_the_world_model() {
        let cfg = SimConfig::default();
        let s = contest(1.0, 5.0);
        let mut scratch = None;
        let rested = opponent_control_effect(&s, &[], &cfg, 0, &mut scratch).clone();
        assert_eq!(rested.ball.vel, Vec2::ZERO);
        assert_eq!(rested.ball.pos, s.ball.pos);
        assert_eq!(rested.players, s.players);
        let free = contest(3.0, 5.0);
        assert_eq!(
            *opponent_control_effect(&free, &[], &cfg, 0, &mut scratch),
            free
        );
        let mut mine = s.clone();
        mine.players[0].pos = s.ball.pos + Vec2::new(-0.8, 0.0);
        assert_eq!(
            *opponent_control_effect(&mine, &[], &cfg, 0, &mut scratch),
            mine
        );
    }

    /// [`Reach::of`] without its floor: every counted player's [`player_reach_cycle`].
    fn reach_plain(state: &MatchState, cfg: &SimConfig, me: usize) -> (u32, u32) {
        let p = &state.players[me];
        let (ball, bv) = (state.ball.pos, state.ball.vel);
        let mut balls = [Vec2::ZERO; 31];
        let n = ball_cache(ball, bv, cfg.ball.decay, &mut balls);
        let mut est = skills::ReachCache::new();
        let (mut mate, mut opp) = (1000, 1000);
        for (i, o) in state.players.iter().enumerate() {
            let is_mate = o.id.side == p.id.side;
            if i == me || (is_mate && o.goalie) {
                continue;
            }
            let c = player_reach_cycle(
                cfg,
                est.get(cfg, o.player_type),
                o,
                o.pos,
                o.vel,
                o.body,
                &balls[..n],
                bv,
                (!is_mate).then(|| o.pos.distance(p.pos)),
                0,
            );
            if is_mate {
                mate = mate.min(c);
            } else {
                opp = opp.min(c);
            }
        }
        (
            if exist_kickable_teammate(state, &[], cfg, me) {
                0
            } else {
                mate
            },
            if exist_kickable_opponent(state, &[], cfg, me) {
                0
            } else {
                opp
            },
        )
    }

    /// Skipping the players whose first searchable cycle cannot beat their team's minimum keeps
    /// the minima, and the own goalie never counts among the teammates: random 4-against-4
    /// states (goalies at unum 1; positions over the pitch and clustered near the ball, speeds
    /// up to the players' and the ball's maxima) give the same table as computing every player.
    #[test]
    fn reach_of_keeps_the_minima_and_leaves_the_own_goalie_out() {
        let cfg = SimConfig::default();
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut cache = skills::ReachCache::new();
        let mut goalie_fastest = 0;
        for case in 0..300 {
            let ball = Vec2::new(next() * 100.0 - 50.0, next() * 60.0 - 30.0);
            let ball_vel = Vec2::from_angle(next() * 6.3) * (next() * 3.0);
            let spread = if case % 2 == 0 { 8.0 } else { 60.0 };
            let players: Vec<PlayerState> = (0..8)
                .map(|k| {
                    let side = if k < 4 { Side::Left } else { Side::Right };
                    let pos = ball + Vec2::new(next() - 0.5, next() - 0.5) * spread;
                    let mut p = PlayerState::new(
                        PlayerId {
                            side,
                            unum: (k % 4 + 1) as u8,
                        },
                        k % 4 == 0,
                        pos,
                        &cfg.stamina,
                    );
                    p.vel = Vec2::from_angle(next() * 6.3) * (next() * 1.05);
                    p.body = next() * 6.3 - 3.15;
                    p
                })
                .collect();
            let state = MatchState::play_on(players, ball, ball_vel);
            for me in 0..8 {
                let r = Reach::of(&state, &[], &cfg, me, &mut cache);
                assert_eq!(
                    (r.mate_min, r.opp_min),
                    reach_plain(&state, &cfg, me),
                    "case {case}, me {me}"
                );
            }
            // With the goalie counted, would it have been the fastest teammate of player 1?
            let goalie = &state.players[0];
            let mut balls = [Vec2::ZERO; 31];
            let n = ball_cache(ball, ball_vel, cfg.ball.decay, &mut balls);
            let g = player_reach_cycle(
                &cfg,
                cache.get(&cfg, 0),
                goalie,
                goalie.pos,
                goalie.vel,
                goalie.body,
                &balls[..n],
                ball_vel,
                None,
                0,
            );
            goalie_fastest += usize::from(g < Reach::of(&state, &[], &cfg, 1, &mut cache).mate_min);
        }
        assert!(
            goalie_fastest > 0,
            "no case where leaving the goalie out matters"
        );
    }
}
