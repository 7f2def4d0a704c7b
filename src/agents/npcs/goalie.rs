//! The Agent2D-like goalie (helios-base `RoleGoalie`, as HFO's built-in defense runs it).
//!
//! # How it works
//! Every cycle [`Goalie::act`] walks Agent2D's decision tree (`shared/spec/npc.md` §2), in the
//! goalie's own frame (own goal at x = −52.5; the right-side goalie sees the server frame rotated
//! by 180°, as librcsc shows it). Every command it returns is body-relative, so no command needs
//! converting back.
//! 0. **No-op weakening** (HA-PPO "easy 1v1", npc.md §3): drawn first, from the goalie's own stream;
//!    on a no-op cycle it sends `Dash(0)` (and would look at the ball).
//! 1. **Catch** when the catch ban is over, the ball is within 1.25 m and inside the penalty box
//!    shrunk by 1 m; aimed 22.62° past the ball.
//! 2. **Clear** when the ball is kickable: a 3.0 m/cycle kick 30 m toward the touchline on the ball's
//!    side, through the widest gap between opponents (`Body_ClearBall2009`, simplified search).
//! 3. **Chase** when the chase situation holds (danger zone in front of goal, a shot on its way, or an
//!    intercept point inside the box that no opponent reaches first): intercept, or run to the
//!    point where the ball's line crosses the goalie's x.
//! 4. **Basic move** otherwise: the positioning target (near post for sharp angles, beside the post
//!    for balls near the line, else on the line from a point 7 m behind the goal through the predicted
//!    ball, 2.7 m off the line), reached through Agent2D's ladder (tackle, stop at point, dangerous
//!    state, correct x, correct body to ±90°, sideways y-move, turn 0) with the dash-power table.
//!
//! Intercept times: its own from its self-intercept table (librcsc `SelfInterceptV13`), the
//! other players' from librcsc's intercept table ([`basic_move::player_reach_cycle`], HFO's fork's
//! `PlayerIntercept::predict` over [`basic_move::ball_cache`]; a kickable player reaches at 0). Before any of
//! it, librcsc's world model rests the ball when the opponent nearest it can kick it and the
//! goalie cannot (`basic_move::opponent_control_effect`, the test with the observer's error
//! margins `basic_move::exist_kickable_opponent`): every intercept time and decision of that
//! cycle sees the ball at rest.
//!
//! **Perception.** The goalie decides on the state it is handed. With the task's `fullstate` on
//! (HFO's `--fullstate`) that is the exact state; off, the env hands it what HFO's goalie would
//! perceive (`agents::perception::Perceiving`: see cycle, view cone, quantisation, librcsc's
//! estimate between sees). [`GoalieConfig::ball_noise`] optionally adds a position error on top.
//! Approximations are listed on each function.

use crate::sim::Vec2Ext;
use crate::skills::Body;
use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::agents::npcs::basic_move;
use crate::hfo::npc::Npc;
use crate::seed::Rng;
use crate::sim::Command;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, Side, Vec2, normalize_angle};
use crate::skills;

/// How the no-op weakening is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoopRule {
    /// No-op with probability `p` each cycle (the HA-PPO paper's stated 30 %: `p = 0.3`).
    Probability(f64),
    /// The seed code's `rand() % 10 / 10 <= 0.3`, which fires for α ∈ {0, 0.1, 0.2, 0.3}: probability 0.4.
    SeedCode,
}

impl NoopRule {
    /// The per-cycle no-op probability.
    pub fn probability(self) -> f64 {
        match self {
            NoopRule::Probability(p) => p.clamp(0.0, 1.0),
            NoopRule::SeedCode => 0.4,
        }
    }
}

/// Goalie settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GoalieConfig {
    /// The no-op weakening (probability 0 = the stock Agent2D goalie).
    pub noop: NoopRule,
    /// Standard deviation of a per-cycle error on the ball position the goalie sees, m (0 = full
    /// state, the default; HFO's NPC sees a noisy ball, see the module doc).
    pub ball_noise: f64,
}

impl Default for GoalieConfig {
    fn default() -> Self {
        GoalieConfig {
            noop: NoopRule::Probability(0.0),
            ball_noise: 0.0,
        }
    }
}

/// What the goalie decided this cycle (exposed for tests and the viewer).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum GoalieDecision {
    /// A no-op cycle of the weakening.
    NoOp,
    /// Catch.
    Catch,
    /// Clear the ball.
    Clear,
    /// Chase: intercept the ball.
    ChaseIntercept,
    /// Chase: run to the catch point on the ball's line.
    ChaseCatchPoint(Vec2),
    /// Basic move toward this target (goalie frame).
    BasicMove(Vec2),
    /// Tackle.
    Tackle,
}

/// The Agent2D-like goalie.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Goalie {
    /// Settings.
    pub config: GoalieConfig,
    /// The decision of the last cycle.
    pub last: Option<GoalieDecision>,
    /// No-op cycles and decisions counted since construction (for the measured no-op frequency).
    pub noop_count: u64,
    /// Cycles played since construction.
    pub cycles: u64,
    /// The reach estimates of the other players' types, kept from cycle to cycle (derived data,
    /// rebuilt when absent or when the config's values differ, so not saved).
    #[serde(skip)]
    estimates: skills::ReachCache,
    /// The buffer of the world model's rested-ball copy (`basic_move::opponent_control_effect`;
    /// scratch space, not saved).
    #[serde(skip)]
    scratch: Option<MatchState>,
}

const CATCHABLE: f64 = 1.30;
const PENALTY_X: f64 = -36.0;
const PENALTY_Y: f64 = 20.16;
const GOAL_Y: f64 = 7.01;

/// The world as the goalie sees it: own goal at x = −52.5.
struct View {
    pos: Vec2,
    vel: Vec2,
    body: f64,
    ball: Vec2,
    ball_vel: Vec2,
    ball_dist: f64,
    opps: [(Vec2, Vec2, f64); 11],
    n_opps: usize,
    /// The goalie's intercept table (librcsc's, [`basic_move::Reach::of`]).
    reach: basic_move::Reach,
}

impl Goalie {
    /// A goalie with these settings.
    pub fn new(config: GoalieConfig) -> Goalie {
        Goalie {
            config,
            last: None,
            noop_count: 0,
            cycles: 0,
            estimates: skills::ReachCache::new(),
            scratch: None,
        }
    }

    /// The decision and command for this cycle.
    pub fn decide(
        &mut self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        rng: &mut Rng,
    ) -> (GoalieDecision, Command) {
        self.cycles += 1;
        // 0. No-op weakening, checked first with the goalie's own stream.
        let p = self.config.noop.probability();
        if p > 0.0 && rng.next_f64() < p {
            self.noop_count += 1;
            return (
                GoalieDecision::NoOp,
                Command::Dash {
                    power: 0.0,
                    dir: 0.0,
                },
            );
        }
        // librcsc's world model rests the ball while an opponent controls it (the goalie's
        // intercept table and every decision below see that).
        let mut scratch = self.scratch.take();
        let state = basic_move::opponent_control_effect(state, &[], cfg, me, &mut scratch);
        let out = self.decide_on(state, cfg, me, rng);
        self.scratch = scratch;
        out
    }

    /// Steps 1–4 of [`Goalie::decide`] on the state as the goalie's world model has it.
    fn decide_on(
        &mut self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        rng: &mut Rng,
    ) -> (GoalieDecision, Command) {
        let v = self.view(state, cfg, me, rng);
        let gp = &state.players[me];
        // 1. Catch.
        let in_catch_rect =
            v.ball.x >= -52.5 && v.ball.x <= PENALTY_X - 1.0 && v.ball.y.abs() <= PENALTY_Y - 1.0;
        if gp.catch_ban == 0 && v.ball_dist < CATCHABLE - 0.05 && in_catch_rect {
            let bearing = normalize_angle((v.ball - v.pos).angle() - v.body).to_degrees();
            let dir = normalize_angle((bearing + 0.5f64.atan2(1.2).to_degrees()).to_radians())
                .to_degrees();
            return (GoalieDecision::Catch, Command::Catch { dir });
        }
        // 2. Clear.
        if skills::is_kickable(Body::new(state, cfg, me)) {
            return (GoalieDecision::Clear, self.clear(state, cfg, me, &v));
        }
        // 3. Chase.
        if self.chase_situation(&v) {
            return self.chase(state, cfg, me, &v);
        }
        // 4. Basic move.
        self.basic_move(state, cfg, me, &v)
    }

    fn to_world(state: &MatchState, me: usize, p: Vec2) -> Vec2 {
        if state.players[me].id.side == Side::Right {
            -p
        } else {
            p
        }
    }

    fn view(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, rng: &mut Rng) -> View {
        let p = &state.players[me];
        let flip = p.id.side == Side::Right;
        let f = |v: Vec2| if flip { -v } else { v };
        let mut ball = f(state.ball.pos);
        if self.config.ball_noise > 0.0 {
            // Sum of uniforms ≈ Gaussian with the configured standard deviation.
            let s = self.config.ball_noise * (3.0f64).sqrt();
            ball += Vec2::new(rng.uniform(-s, s), rng.uniform(-s, s)) * (1.0 / 2f64.sqrt());
        }
        let ball_vel = f(state.ball.vel);
        let pos = f(p.pos);
        let body = normalize_angle(p.body + if flip { PI } else { 0.0 });
        let mut opps = [(Vec2::ZERO, Vec2::ZERO, 0.0); 11];
        let mut n_opps = 0;
        for o in state.players.iter().filter(|o| o.id.side != p.id.side) {
            if n_opps < opps.len() {
                opps[n_opps] = (
                    f(o.pos),
                    f(o.vel),
                    normalize_angle(o.body + if flip { PI } else { 0.0 }),
                );
                n_opps += 1;
            }
        }
        // librcsc's intercept table, its own reach from its self-intercept table in goalie mode
        // (`interceptTable().selfStep()`).
        View {
            pos,
            vel: f(p.vel),
            body,
            ball,
            ball_vel,
            ball_dist: pos.distance(ball),
            opps,
            n_opps,
            reach: basic_move::Reach::of(state, &[], cfg, me, &mut self.estimates),
        }
    }

    /// `Body_ClearBall2009`, simplified: aim 30 m toward the ball-side touchline, upfield, at the
    /// direction (30°–75° then −30°…30°) with the widest angular clearance from opponents.
    fn clear(&self, state: &MatchState, cfg: &SimConfig, me: usize, v: &View) -> Command {
        let s = if v.ball.y >= 0.0 { 1.0 } else { -1.0 };
        let free = |dir: f64| -> f64 {
            let mut m = PI;
            for &(op, _, _) in &v.opps[..v.n_opps] {
                m = m.min(normalize_angle((op - v.ball).angle() - dir).abs());
            }
            m
        };
        let mut best = (f64::NEG_INFINITY, 0.0);
        for d in (30..=75).chain((-30..30).rev()) {
            let dir = (s * d as f64).to_radians();
            let c = free(dir);
            if c > best.0 {
                best = (c, dir);
            }
        }
        let target = Goalie::to_world(state, me, v.ball + Vec2::polar(30.0, best.1));
        skills::smart_kick(Body::new(state, cfg, me), target, 3.0)
            .map(|(c, _)| c)
            .unwrap_or_default()
    }

    /// `is_ball_chase_situation` (npc.md §2.3).
    fn chase_situation(&self, v: &View) -> bool {
        let next = v.ball + v.ball_vel;
        if next.x < -44.5 && next.y.abs() < 10.01 {
            if v.reach.mate_kickable {
                return false;
            }
            if v.ball_dist < 3.0 && v.reach.self_min <= 3 {
                return true;
            }
            if v.reach.self_min > v.reach.opp_min + 3 && v.reach.opp_min < 7 {
                return false;
            }
            return true;
        }
        if self.shot_moving(v) && v.reach.self_min < v.reach.opp_min {
            return true;
        }
        let p = ball_at(v.ball, v.ball_vel, v.reach.self_min);
        let thr = 1.0 + 0.1 * v.ball_dist;
        if p.y.abs() > PENALTY_Y - thr || p.x > PENALTY_X - thr {
            return false;
        }
        if v.reach.mate_kickable && !v.reach.opp_kickable {
            return false;
        }
        if v.reach.opp_min + 2 <= v.reach.self_min {
            return false;
        }
        let my_d = v.pos.distance(p);
        let opp_d = v.opps[..v.n_opps]
            .iter()
            .map(|o| o.0.distance(p))
            .fold(f64::INFINITY, f64::min);
        opp_d >= my_d - 2.0
    }

    /// A shot on its way into the goal (npc.md §2.3 `shot_moving`).
    fn shot_moving(&self, v: &View) -> bool {
        if v.ball_dist > 30.0 || v.ball.x > -34.5 || v.reach.opp_kickable || v.reach.mate_kickable {
            return false;
        }
        if v.ball_vel.x.abs() < 0.1 {
            return v.ball.x < -46.0 && v.ball.y.abs() < 9.01;
        }
        let t = (-52.5 - v.ball.x) / v.ball_vel.x;
        if t < 0.0 {
            return false;
        }
        let y0 = v.ball.y + v.ball_vel.y * t;
        let fin = v.ball + v.ball_vel * (1.0 / (1.0 - 0.94));
        y0.abs() < 9.01
            && v.ball.x < -40.0
            && v.ball.y.abs() < 15.0
            && v.ball_vel.length() > 0.5
            && fin.x < -50.5
    }

    /// `Bhv_GoalieChaseBall::execute` (HFO `src/bhv_goalie_chase_ball.cpp:55-209`), in order:
    /// 1. `Bhv_BasicTackle(0.8, 90)`;
    /// 2. the intercept point P (the ball after `self_min` cycles) well inside the box (x > −53.5,
    ///    margins 1 + 0.1·ball distance): `Body_Intercept`;
    /// 3. X, where the ball's line (infinite, both ways, as librcsc's `Line2D`) crosses the
    ///    vertical line through the goalie. No X, the goalie within 0.8·catch area of the line, or
    ///    |X.y| > goal half width + 3, and no opponent on the ball: intercept if the goalie is no
    ///    more than 2 cycles behind the opponents and P is inside the box (x > −54.5), else go to
    ///    the catch point at the ball itself;
    /// 4. X outside the box shrunk by the catch area: intercept;
    /// 5. the goalie's inertia end point within max(0.5, 0.2 + 0.1·ball distance) of X:
    ///    `Body_StopDash`;
    /// 6. else go to the catch point X (with the ball beyond x = −35 pulled to the middle: y = 0 on
    ///    the ball's far side, else halved).
    fn chase(
        &self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        v: &View,
    ) -> (GoalieDecision, Command) {
        if let Some(c) = self.tackle(state, cfg, me, v) {
            return (GoalieDecision::Tackle, c);
        }
        let catch = skills::catchable_area(cfg);
        let p = ball_at(v.ball, v.ball_vel, v.reach.self_min);
        let thr = 1.0 + 0.1 * v.ball_dist;
        let in_box =
            |min_x: f64| p.x > min_x && p.x < PENALTY_X - thr && p.y.abs() < PENALTY_Y - thr;
        let intercept = || {
            (
                GoalieDecision::ChaseIntercept,
                self.intercept(state, cfg, me, v),
            )
        };
        if in_box(-53.5) {
            return intercept();
        }
        // The ball's line: through the ball along its velocity's direction (librcsc's
        // `Vector2D::th` of a zero vector is 0°, so a ball at rest gives a line along x).
        let dir = v.ball_vel.y.atan2(v.ball_vel.x);
        let (sin, cos) = dir.sin_cos();
        let line_dist = ((v.pos - v.ball).x * sin - (v.pos - v.ball).y * cos).abs();
        // `Line2D::intersection` with x = self.x: invalid for (nearly) parallel lines.
        let cross = (20.0 * cos.abs() >= 1e-6)
            .then(|| Vec2::new(v.pos.x, v.ball.y + (v.pos.x - v.ball.x) * sin / cos));
        if (cross.is_none()
            || line_dist < 0.8 * catch
            || cross.is_some_and(|x| x.y.abs() > GOAL_Y + 3.0))
            && !v.reach.opp_kickable
        {
            if v.reach.self_min <= v.reach.opp_min + 2 && in_box(-54.5) {
                return intercept();
            }
            return (
                GoalieDecision::ChaseCatchPoint(v.ball),
                self.go_to_catch_point(state, cfg, me, v, v.ball),
            );
        }
        let Some(mut x) = cross.filter(|x| {
            x.x.abs() <= 52.5 + catch && x.x <= PENALTY_X - catch && x.y.abs() <= PENALTY_Y - catch
        }) else {
            return intercept();
        };
        let ty = &cfg.player_types[state.players[me].player_type];
        let fin = skills::inertia_final_point(v.pos, v.vel, ty.player_decay);
        if fin.distance(x) < (0.2 + 0.1 * v.ball_dist).max(0.5) {
            let gp = &state.players[me];
            let c = stop_dash(gp.vel, gp.body, gp.effort, ty.dash_power_rate, &cfg.dash)
                .unwrap_or(Command::Turn { moment: 0.0 });
            return (GoalieDecision::ChaseCatchPoint(x), c);
        }
        if v.ball.x > -35.0 {
            x.y = if v.ball.y * x.y < 0.0 { 0.0 } else { x.y * 0.5 };
        }
        (
            GoalieDecision::ChaseCatchPoint(x),
            self.go_to_catch_point(state, cfg, me, v, x),
        )
    }

    /// The goalie's `Body_Intercept2009::execute`: `doKickableOpponentCheck` first (an opponent
    /// on the ball within 2 m of it and of the goalie, nearer the goal than the goalie will be:
    /// charge its next position), then the `goalie_best` no-turn candidate, then the fastest
    /// entry of the self-intercept table. (librcsc's other `getBestIntercept` rules are left
    /// out: they choose among several entries per cycle — forward, back and side-dash plans —
    /// where our table keeps one; applied to it they favour late no-turn entries, and the
    /// goalie let in 13 % of `penalty`'s straight shots instead of 0.5 %.)
    fn intercept(&self, state: &MatchState, cfg: &SimConfig, me: usize, v: &View) -> Command {
        if let Some(c) = basic_move::charge_kickable_opponent(state, cfg, me, &v.reach) {
            return c;
        }
        let b = Body::new(state, cfg, me);
        skills::goalie_best_intercept(b, v.reach.opp_min)
            .or_else(|| skills::intercept(b))
            .unwrap_or(Command::Turn { moment: 0.0 })
    }

    /// `GO_TO_CATCH_POINT`: dash forward or backward if the point is (nearly) straight ahead or behind,
    /// else turn to line up.
    fn go_to_catch_point(
        &self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        v: &View,
        t: Vec2,
    ) -> Command {
        let p = &state.players[me];
        let ty = &cfg.player_types[p.player_type];
        let rel = t - v.pos;
        let a = normalize_angle(rel.angle() - v.body).to_degrees();
        let buf = (0.9 * CATCHABLE).atan2(rel.length()).to_degrees().abs();
        if a.abs() < buf {
            Command::Dash {
                power: (p.stamina + ty.extra_stamina).min(100.0),
                dir: 0.0,
            }
        } else if a.abs() > 180.0 - buf {
            let avail = p.stamina + ty.extra_stamina;
            Command::Dash {
                power: if avail < 200.0 {
                    -(avail / 2.0)
                } else {
                    -100.0
                },
                dir: 0.0,
            }
        } else if a.abs() < 90.0 {
            Command::Turn {
                moment: skills::turn_moment_for(p, ty, a),
            }
        } else {
            let b = normalize_angle((a - 180.0).to_radians()).to_degrees();
            Command::Turn {
                moment: skills::turn_moment_for(p, ty, b),
            }
        }
    }

    /// `Bhv_BasicTackle(0.8, 90)`, simplified: tackle when the success probability is ≥ 0.8 and an
    /// opponent can kick or the ball heads into the goal; direction away from the own goal toward
    /// the nearer touchline.
    ///
    /// Kept simplified on purpose: with the field players' v14 rule in its place
    /// ([`basic_move::basic_tackle`]: "the ball will be in our goal" judged at the goalie's own
    /// intercept point, which for a shot it can reach lies in front of the goal, so it rarely
    /// tackles and catches instead) the full-state goalie let 2 of 2,000 straight `chase` shots in,
    /// against HFO's 16 (`tests/agents/goalie.rs`); this form, which tackles whenever the ball heads
    /// for the goal, lets in as many as HFO's. Which part of HFO's goalie loses those shots is open.
    fn tackle(&self, state: &MatchState, cfg: &SimConfig, me: usize, v: &View) -> Option<Command> {
        let t = &cfg.tackle;
        let r = (v.ball - v.pos).rotate(Vec2::from_angle(-v.body));
        if r.x <= 0.0 {
            return None;
        }
        let fail = (r.x / t.tackle_dist).powf(t.tackle_exponent)
            + (r.y.abs() / t.tackle_width).powf(t.tackle_exponent);
        if 1.0 - fail < 0.8 {
            return None;
        }
        let into_goal = v.ball_vel.x < 0.0 && {
            let tt = (-52.5 - v.ball.x) / v.ball_vel.x;
            (v.ball.y + v.ball_vel.y * tt).abs() < 8.01
        };
        if !(v.reach.opp_kickable || into_goal) {
            return None;
        }
        let _ = (state, me);
        let side = if v.ball.y >= 0.0 { 1.0 } else { -1.0 };
        let want = Vec2::new(1.0, side).angle(); // upfield and out
        let dir = normalize_angle(want - v.body).to_degrees();
        Some(Command::Tackle { dir })
    }

    /// `getTargetPoint` (npc.md §2.5), goalie frame.
    pub fn target_point(
        ball: Vec2,
        ball_vel: Vec2,
        step: u32,
        opp_min: u32,
        opp_kickable: bool,
    ) -> Vec2 {
        const BASE_X: f64 = -49.8;
        let b = ball_at(ball, ball_vel, step);
        let post_p = Vec2::new(-52.5, GOAL_Y);
        let post_m = Vec2::new(-52.5, -GOAL_Y);
        let ang = |v: Vec2| v.angle().to_degrees();
        if b.y > 10.01 && (-140.0..-90.0).contains(&ang(post_p - b)) {
            return Vec2::new(-51.5, 7.011);
        }
        if b.y < -10.01 && (90.0..140.0).contains(&ang(post_m - b)) {
            return Vec2::new(-51.5, -7.011);
        }
        if b.x < -44.5 && b.y.abs() > 9.01 {
            return Vec2::new(BASE_X, b.y.signum() * 6.91);
        }
        let vp = Vec2::new(-59.5, 0.0);
        let mut q = if opp_kickable {
            b
        } else {
            ball_at(b, ball_vel, opp_min.min(5))
        };
        q.x = q.x.max(vp.x + 0.1);
        let y = vp.y + (q.y - vp.y) * (BASE_X - vp.x) / (q.x - vp.x);
        Vec2::new(BASE_X, y.clamp(-(GOAL_Y - 0.5), GOAL_Y - 0.5))
    }

    /// `getBasicDashPower` (npc.md §2.7).
    fn basic_power(
        &self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        v: &View,
        m: Vec2,
    ) -> f64 {
        let p = &state.players[me];
        let inc = cfg.player_types[p.player_type].stamina_inc_max * p.recovery;
        if (v.pos.x - m.x).abs() > 3.0 {
            return 100.0;
        }
        if v.ball.x > -30.0 {
            return if p.stamina < 7200.0 { inc * 0.5 } else { inc };
        }
        if v.ball.x > PENALTY_X {
            if v.ball.y.abs() > 20.0 {
                return inc;
            }
            if v.ball_vel.x > 1.0 {
                return inc * 0.5;
            }
            if v.reach.opp_min <= 3 {
                return 100.0;
            }
            return if p.stamina < 5600.0 { inc * 0.7 } else { 60.0 };
        }
        if v.ball.y.abs() < 15.0 || v.ball.y * v.pos.y < 0.0 {
            100.0
        } else {
            inc
        }
    }

    fn basic_move(
        &self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        v: &View,
    ) -> (GoalieDecision, Command) {
        let step = if v.reach.opp_kickable || v.reach.mate_kickable {
            0
        } else {
            v.reach.mate_min.min(v.reach.opp_min).min(30)
        };
        let m = Goalie::target_point(
            v.ball,
            v.ball_vel,
            step,
            v.reach.opp_min,
            v.reach.opp_kickable,
        );
        let decision = GoalieDecision::BasicMove(m);
        // 1. Tackle.
        if let Some(c) = self.tackle(state, cfg, me, v) {
            return (GoalieDecision::Tackle, c);
        }
        let p = &state.players[me];
        let ty = &cfg.player_types[p.player_type];
        let fin = v.pos + v.vel * (1.0 / (1.0 - ty.player_decay));
        let tol = (0.1 * v.ball_dist).max(0.5);
        let world = |x: Vec2| Goalie::to_world(state, me, x);
        let goal_c = Vec2::new(-52.5, 0.0);
        // The ball's angle seen from the goal centre is 60° or more: a cross from the side.
        let wide = (v.ball - goal_c).angle().to_degrees().abs() >= 60.0;
        let next = v.ball + v.ball_vel;
        // 2. Prepare for a deep cross (`doPrepareDeepCross`): the target is near a post and the
        //    ball wide: get there, then face ±10° (toward the field, the ball's side).
        if m.y.abs() >= GOAL_Y - 0.8 && wide {
            if fin.distance(m) > tol {
                let pw = self.basic_power(state, cfg, me, v, m);
                return (
                    decision,
                    self.go_to_point_look_ball(state, cfg, me, v, m, tol, pw),
                );
            }
            let want = if v.ball.y < 0.0 { 10f64 } else { -10.0 };
            let off = normalize_angle(want.to_radians() - v.body).to_degrees();
            return (
                decision,
                Command::Turn {
                    moment: skills::turn_moment_for(p, ty, off),
                },
            );
        }
        // 3. Stop at the point.
        if v.pos.distance(m) < tol && fin.distance(m) >= tol {
            return (
                decision,
                stop_dash(p.vel, p.body, p.effort, ty.dash_power_rate, &cfg.dash)
                    .unwrap_or(Command::Turn { moment: 0.0 }),
            );
        }
        // 4. Dangerous state: an opponent with the ball close in front of goal: block its line
        //    2.5 m goal-side (never stepping out), else go to the target at full power.
        if (m.x - v.pos.x).abs() > 0.5
            && next.x < -41.5
            && next.y.abs() < 8.01
            && let Some(opp) = v.opps[..v.n_opps]
                .iter()
                .map(|o| o.0)
                .min_by(|a, b| a.distance(v.ball).total_cmp(&b.distance(v.ball)))
                .filter(|o| o.distance(v.ball) < 2.0)
        {
            let mut k = Vec2::new(opp.x - 2.5, m.y);
            if v.pos.x < k.x {
                k.x = v.pos.x;
            }
            if let Some(c) = self.go_to_move_point(state, cfg, me, v, k) {
                return (decision, c);
            }
            return (
                decision,
                self.go_to_point_look_ball(state, cfg, me, v, m, tol, 100.0),
            );
        }
        // 5. Correct x.
        if (m.x - v.pos.x).abs() >= 0.5
            && ((!v.reach.opp_kickable && v.reach.opp_min >= 4) || v.ball_dist > 18.0)
        {
            let pw = self.basic_power(state, cfg, me, v, m);
            if !v.reach.opp_kickable && v.ball_dist > 30.0 {
                let c = skills::go_to_point(Body::new(state, cfg, me), world(m), 0.5, pw)
                    .unwrap_or_else(|| {
                        let want = if v.body > 0.0 { 90f64 } else { -90.0 };
                        let off = normalize_angle(want.to_radians() - v.body).to_degrees();
                        Command::Turn {
                            moment: skills::turn_moment_for(p, ty, off),
                        }
                    });
                return (decision, c);
            }
            return (
                decision,
                self.go_to_point_look_ball(state, cfg, me, v, m, 0.5, pw),
            );
        }
        // 6. Correct the body to ±90° (across the goal mouth), unless the ball is wide.
        let want = if next.y < 0.0 { -90f64 } else { 90.0 };
        let nearest_opp = v.opps[..v.n_opps]
            .iter()
            .map(|o| o.0.distance(v.ball))
            .fold(100.0, f64::min);
        let body_off = normalize_angle(want.to_radians() - v.body).to_degrees();
        if body_off.abs() >= 5.0
            && !wide
            && (nearest_opp > 7.0
                || v.ball_dist > 20.0
                || ((m.y - v.pos.y).abs() < 1.0 && !v.reach.opp_kickable))
        {
            return (
                decision,
                Command::Turn {
                    moment: skills::turn_moment_for(p, ty, body_off),
                },
            );
        }
        // 7. Y-move: sideways dash along the body when it is already across the goal.
        if let Some(c) = self.go_to_move_point(state, cfg, me, v, m) {
            return (decision, c);
        }
        // 8. Correct the body without the opponent condition.
        if body_off.abs() >= 5.0 && !wide {
            return (
                decision,
                Command::Turn {
                    moment: skills::turn_moment_for(p, ty, body_off),
                },
            );
        }
        // 9. Nothing to do.
        (decision, Command::Turn { moment: 0.0 })
    }

    /// `doGoToMovePoint` (npc.md §2.6 step 7): nothing when the y gap is within
    /// max(0.5, 0.08·ball distance); with the body across the goal (within 7° of ±90°) a dash
    /// along it, just strong enough, forward or backward; otherwise go to the point looking at
    /// the ball.
    fn go_to_move_point(
        &self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        v: &View,
        m: Vec2,
    ) -> Option<Command> {
        let p = &state.players[me];
        let ty = &cfg.player_types[p.player_type];
        let ytol = (0.08 * v.ball_dist).max(0.5);
        let dy = m.y - v.pos.y;
        if dy.abs() < ytol {
            return None;
        }
        let pw = self.basic_power(state, cfg, me, v, m);
        let body_deg = v.body.to_degrees();
        if (body_deg.abs() - 90.0).abs() < 7.0 {
            let mut pw = pw.min(dy.abs() / (ty.dash_power_rate * p.effort));
            if (dy > 0.0 && body_deg < 0.0) || (dy <= 0.0 && body_deg > 0.0) {
                pw = -pw;
            }
            return Some(Command::Dash {
                power: pw.clamp(-100.0, 100.0),
                dir: 0.0,
            });
        }
        Some(self.go_to_point_look_ball(state, cfg, me, v, m, ytol, pw))
    }

    /// `Bhv_GoToPointLookBall` (helios-base `bhv_go_to_point_look_ball.cpp`), as the goalie
    /// uses it: nothing (turn 0) when the final inertia point is within `thr`; a normal
    /// `Body_GoToPoint` when the target lies within 85° of the ball as seen from the next
    /// position (else the body turns to the ball); otherwise back-pedal: turn the back to the
    /// target (margin max(6°, atan(1.30 / distance))) and dash backward at full `power`.
    #[expect(
        clippy::too_many_arguments,
        reason = "agent2d's behaviour takes these inputs one by one"
    )]
    fn go_to_point_look_ball(
        &self,
        state: &MatchState,
        cfg: &SimConfig,
        me: usize,
        v: &View,
        target: Vec2,
        thr: f64,
        power: f64,
    ) -> Command {
        let p = &state.players[me];
        let ty = &cfg.player_types[p.player_type];
        let fin = v.pos + v.vel * (1.0 / (1.0 - ty.player_decay));
        if fin.distance(target) < thr {
            return Command::Turn { moment: 0.0 };
        }
        let my_next = v.pos + v.vel;
        let ball_next = v.ball + v.ball_vel;
        let diff = normalize_angle((target - my_next).angle() - (ball_next - my_next).angle());
        if diff.abs().to_degrees() < 85.0 {
            return skills::go_to_point(
                Body::new(state, cfg, me),
                Goalie::to_world(state, me, target),
                thr,
                power,
            )
            .unwrap_or_else(|| {
                let off = normalize_angle((ball_next - my_next).angle() - v.body).to_degrees();
                Command::Turn {
                    moment: skills::turn_moment_for(p, ty, off),
                }
            });
        }
        let rev = (my_next - target).angle();
        let off = normalize_angle(rev - v.body);
        let margin = 6f64.max(
            CATCHABLE
                .atan2((target - my_next).length())
                .to_degrees()
                .abs(),
        );
        if off.abs().to_degrees() > margin {
            Command::Turn {
                moment: skills::turn_moment_for(p, ty, off.to_degrees()),
            }
        } else {
            Command::Dash {
                power: skills::safety_dash_power(p, cfg, -power),
                dir: 0.0,
            }
        }
    }
}

impl crate::agents::npcs::perception::OnBeliefs for Goalie {}

impl Npc for Goalie {
    fn act(&mut self, state: &MatchState, cfg: &SimConfig, me: usize, rng: &mut Rng) -> Command {
        let (d, c) = self.decide(state, cfg, me, rng);
        self.last = Some(d);
        c
    }

    fn save(&self) -> Option<serde_json::Value> {
        crate::hfo::npc::save_serde(self)
    }

    fn load(&mut self, state: &serde_json::Value) -> Result<(), String> {
        crate::hfo::npc::load_serde(self, state)
    }
}

/// The ball after `n` cycles of free motion (decay 0.94).
pub fn ball_at(pos: Vec2, vel: Vec2, n: u32) -> Vec2 {
    skills::inertia_point(pos, vel, 0.94, n)
}

/// `Body_StopDash`: the dash (over the 45° dash directions) that best cancels the velocity;
/// `None` when the power would be below 1.
fn stop_dash(
    vel: Vec2,
    body: f64,
    effort: f64,
    rate: f64,
    d: &crate::sim::config::DashParams,
) -> Option<Command> {
    let speed = vel.length();
    if speed < 1e-3 {
        return None;
    }
    let rel = normalize_angle(vel.angle() + PI - body).to_degrees();
    let dir = 45.0 * (rel / 45.0).round_ties_even();
    let a = dir.abs();
    let dir_rate = if a > 90.0 {
        d.back_dash_rate - (d.back_dash_rate - d.side_dash_rate) * (1.0 - (a - 90.0) / 90.0)
    } else {
        d.side_dash_rate + (1.0 - d.side_dash_rate) * (1.0 - a / 90.0)
    };
    let power = (speed / (effort * rate * dir_rate)).min(100.0);
    (power >= 1.0).then_some(Command::Dash { power, dir })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_point_cases() {
        // Normal: on the line from (-59.5, 0) through the ball, 2.7 m off the line.
        let t = Goalie::target_point(Vec2::new(-30.0, 10.0), Vec2::ZERO, 0, 1000, false);
        assert!((t.x + 49.8).abs() < 1e-9);
        assert!((t.y - 10.0 * 9.7 / 29.5).abs() < 1e-9);
        // Clamped to ±6.51.
        // (the line through (−40, 14) meets x = −49.8 at y = 6.96)
        let t = Goalie::target_point(Vec2::new(-40.0, 14.0), Vec2::ZERO, 0, 1000, false);
        assert!((t.y - 6.51).abs() < 1e-9, "{t:?}");
        // Ball near the goal line outside the posts.
        assert_eq!(
            Goalie::target_point(Vec2::new(-46.0, -12.0), Vec2::ZERO, 0, 1000, true),
            Vec2::new(-49.8, -6.91)
        );
        // Sharp angle: near post.
        assert_eq!(
            Goalie::target_point(Vec2::new(-52.0, 15.0), Vec2::ZERO, 0, 1000, true),
            Vec2::new(-51.5, 7.011)
        );
    }

    #[test]
    fn noop_rules() {
        assert_eq!(NoopRule::SeedCode.probability(), 0.4);
        assert_eq!(NoopRule::Probability(0.3).probability(), 0.3);
    }
}
