//! `Body_Intercept2009` and its self-intercept table: the dash tables, the reach-cycle estimate
//! and the fastest reachable interception.

use super::*;
use crate::sim::Vec2Ext;

/// Cumulative full-power dash distances from rest of one player type (`PlayerType`'s dash
/// distance table), for `cyclesToReachDistance`.
#[derive(Clone, Copy, Debug)]
pub(super) struct DashTable {
    cum: [f64; 33],
    vmax: f64,
}

impl DashTable {
    pub(super) fn new(cfg: &SimConfig, ty: &PlayerType) -> DashTable {
        let accel = (cfg.dash.max_dash_power * ty.dash_power_rate * ty.effort_max)
            .min(cfg.player.player_accel_max);
        let mut cum = [0.0; 33];
        let (mut v, mut x) = (0.0, 0.0);
        for c in cum.iter_mut().skip(1) {
            v = (v + accel).min(ty.player_speed_max);
            x += v;
            *c = x;
            v *= ty.player_decay;
        }
        DashTable {
            cum,
            vmax: real_speed_max(cfg, ty).max(1e-3),
        }
    }

    /// `cycles(dist) > c`, in O(1) for short horizons.
    #[inline]
    pub(super) fn needs_more_than(&self, dist: f64, c: u32) -> bool {
        match self.cum.get(c as usize) {
            Some(&reach) => dist > 1e-9 && dist > reach,
            None => self.cycles(dist) > c,
        }
    }

    /// Cycles of full-power dashing from rest to cover `dist`.
    pub(super) fn cycles(&self, dist: f64) -> u32 {
        if dist <= 1e-9 {
            return 0;
        }
        let last = self.cum.len() - 1;
        if dist > self.cum[last] {
            return last as u32 + ((dist - self.cum[last]) / self.vmax).ceil() as u32;
        }
        self.cum.partition_point(|&c| c < dist) as u32
    }
}

/// librcsc's reach estimate for one player type, as agent2d's action generators use it to
/// check opponents: `PlayerType::cyclesToReachDistance` (full-power dashes from rest) and
/// `realSpeedMax` (the turns are [`predict_turn_cycles`]).
#[derive(Clone, Copy, Debug)]
pub struct ReachEstimate {
    pub(super) table: DashTable,
    /// `PlayerType::realSpeedMax`, m/cycle.
    pub real_speed_max: f64,
    /// `estimate_virtual_dash_distance` for `posCount` 0..=10.
    virtual_dash: [f64; 11],
}

impl ReachEstimate {
    /// The estimates for player type `ty`.
    pub fn new(cfg: &SimConfig, ty: &PlayerType) -> ReachEstimate {
        let vmax = real_speed_max(cfg, ty);
        let v = 0.8 * vmax;
        let mut virtual_dash = [0.0; 11];
        for i in 1..virtual_dash.len() {
            let k = i as f64;
            virtual_dash[i] = virtual_dash[i - 1] + v * (-(k * k) / 15.0).exp();
        }
        ReachEstimate {
            table: DashTable::new(cfg, ty),
            real_speed_max: vmax,
            virtual_dash,
        }
    }

    /// `FieldAnalyzer::estimate_virtual_dash_distance`: how much nearer a player of this type
    /// last seen `pos_count` cycles ago may be, m — Σ_{i=1..min(pos_count, 10)}
    /// 0.8·realSpeedMax·exp(−i²/15) (tabulated once per type).
    pub fn virtual_dash_distance(&self, pos_count: u32) -> f64 {
        self.virtual_dash[pos_count.min(10) as usize]
    }

    /// `cyclesToReachDistance(dist)`.
    pub fn dash_cycles(&self, dist: f64) -> u32 {
        self.table.cycles(dist)
    }
}

/// The [`ReachEstimate`]s of the player types met, so that per-candidate opponent checks (and a
/// player's decisions cycle after cycle) do not rebuild them (HFO uses type 0 only). Each slot
/// is keyed by everything an estimate is computed from (the type's dash power rate, maximum
/// effort, speed maximum and decay, and the config's maximum dash power and acceleration), so a
/// cache kept across calls with another config or type list rebuilds rather than answers stale.
#[derive(Clone, Copy, Debug)]
pub struct ReachCache {
    key: [[u64; 6]; 4],
    est: [Option<ReachEstimate>; 4],
}

impl Default for ReachCache {
    fn default() -> Self {
        ReachCache::new()
    }
}

impl ReachCache {
    /// An empty cache.
    pub fn new() -> ReachCache {
        ReachCache {
            key: [[0; 6]; 4],
            est: [None; 4],
        }
    }

    /// The estimates of player type `player_type` (an out-of-range type uses type 0's), by
    /// reference (they are a few hundred bytes; the hot opponent checks read a field or two).
    /// A fifth kind replaces the last slot's.
    pub fn get(&mut self, cfg: &SimConfig, player_type: usize) -> &ReachEstimate {
        let t = if player_type < cfg.player_types.len() {
            player_type
        } else {
            0
        };
        let ty = &cfg.player_types[t];
        let key = [
            ty.dash_power_rate,
            ty.effort_max,
            ty.player_speed_max,
            ty.player_decay,
            cfg.dash.max_dash_power,
            cfg.player.player_accel_max,
        ]
        .map(f64::to_bits);
        let k = (0..self.key.len())
            .find(|&k| self.est[k].is_none() || self.key[k] == key)
            .unwrap_or(self.key.len() - 1);
        if self.key[k] != key {
            self.key[k] = key;
            self.est[k] = None;
        }
        self.est[k].get_or_insert_with(|| ReachEstimate::new(cfg, ty))
    }
}

/// `FieldAnalyzer::predict_player_turn_cycle`: turns a player needs before dashing toward a
/// target `target_dist` away in direction `target_angle` (radians), with a turn margin of
/// max(15°, asin(dist_thr/dist)) and (if `back`) a backward dash for targets closer than 5 m.
#[expect(
    clippy::too_many_arguments,
    reason = "librcsc's function takes these inputs one by one"
)]
pub fn predict_turn_cycles(
    cfg: &SimConfig,
    ty: &PlayerType,
    body: f64,
    speed: f64,
    target_dist: f64,
    target_angle: f64,
    dist_thr: f64,
    back: bool,
) -> u32 {
    let mut diff = normalize_angle(target_angle - body).abs() / DEG;
    if back
        && target_dist < 5.0
        && diff > 90.0
        && cfg.dash.min_dash_power < -cfg.dash.max_dash_power + 1.0
    {
        diff = (diff - 180.0).abs();
    }
    let margin = if dist_thr < target_dist {
        (dist_thr / target_dist).asin().max(15.0 * DEG) / DEG
    } else {
        180.0
    };
    let mut n = 0;
    let mut sp = speed;
    while diff > margin && n < 16 {
        diff -= max_turn_deg(cfg, ty, sp);
        sp *= ty.player_decay;
        n += 1;
    }
    n
}

/// Cycles a player needs to get within `margin` of `target`: librcsc-style turn count (turn
/// margin max(15°, asin(margin/dist))) plus full-power dashes from rest, +1 when it turns (the
/// estimate HFO's generators use).
pub fn reach_cycles(cfg: &SimConfig, p: &PlayerState, target: Vec2, margin: f64) -> u32 {
    let ty = ptype(cfg, p);
    let rel = target - p.pos;
    let dist = rel.length();
    if dist <= margin {
        return 0;
    }
    let turns = predict_turn_cycles(
        cfg,
        ty,
        p.body,
        p.vel.length(),
        dist,
        rel.angle(),
        margin,
        true,
    );
    let dashes = DashTable::new(cfg, ty).cycles(dist - margin);
    dashes + if turns > 0 { turns + 1 } else { 0 }
}

// ---------------------------------------------------------------------------------------------
// Self-intercept table and Body_Intercept
// ---------------------------------------------------------------------------------------------

/// One entry of the self-intercept table: how this player gets the ball within control range at
/// cycle [`InterceptStep::cycle`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterceptStep {
    /// The future cycle (1 = after the next server step).
    pub cycle: u32,
    /// Turn cycles first.
    pub turns: u32,
    /// Dash cycles after the turns (0: the ball comes within reach while coasting).
    pub dashes: u32,
    /// Dash direction relative to the body, degrees (0, ±45, ±90).
    pub dash_dir: f64,
    /// Backward dashes (negative power) after turning the back toward the ball.
    pub back: bool,
    /// Power of the first dash, ≥ 0 (negated when `back`).
    pub power: f64,
    /// Global body direction to turn to before dashing (radians); the body when `turns == 0`.
    pub face: f64,
    /// The ball's predicted position at `cycle`.
    pub ball: Vec2,
}

impl InterceptStep {
    /// Turn plus dash cycles.
    pub fn steps(&self) -> u32 {
        self.turns + self.dashes
    }
}

/// librcsc's self-intercept table (`intercept_table.cpp`, `self_intercept_v13.cpp`, simplified):
/// for each future cycle n = 1..=100 of the ball's predicted (noise-free) path, the minimal turn +
/// dash cycles with which this player, using its real dash model (effort, dash power rate,
/// direction rates, decay, turn inertia), brings the ball within
/// kickable_area − [`KICKABLE_BUFFER`] − [`INTERCEPT_BUFFER`] by cycle n.
///
/// Modes per cycle: coasting (0 dashes); turns then forward dashes; turns then backward dashes
/// (negative power, only when the ball point is within 5 m and stamina is above the recovery
/// threshold + 500); 45°/90° side dashes without turning (only for n ≤ 3). Among the modes the
/// fewest steps win (ties: forward, side, back, then the lower first-dash power). The dash displacement uses the closed form
/// Σ (1 − decayᵏ)/(1 − decay) per full-power dash, which is exact while the speed caps do not bind.
/// The prediction stops when the ball is more than 5 m outside the pitch.
#[derive(Clone, Debug)]
pub struct InterceptTable {
    steps: [Option<InterceptStep>; INTERCEPT_MAX_CYCLE + 1],
    computed: usize,
    first: Option<usize>,
}

impl InterceptTable {
    /// The whole table (all cycles up to the horizon).
    pub fn new(b: Body<'_>) -> InterceptTable {
        InterceptTable::compute(b, true)
    }

    /// Computes the table; with `full == false` it stops at the first reachable cycle.
    pub fn compute(b: Body<'_>, full: bool) -> InterceptTable {
        InterceptTable::compute_with(b, full, false)
    }

    /// As [`InterceptTable::compute`]; with `goalie_mode`, a goalie's ball points inside its own
    /// penalty area after an opponent's touch count as reached within the catchable area less
    /// 0.15 (librcsc's goalie mode, what `interceptTable().selfStep()` reports to the goalie's
    /// decisions). [`intercept`] executes on the table without it: librcsc's `Body_Intercept`
    /// candidate choice (`getBestIntercept`) is approximated by the first field-radius entry,
    /// which reproduces HFO's goalie in oracle trace L.
    pub fn compute_with(b: Body<'_>, full: bool, goalie_mode: bool) -> InterceptTable {
        let mut t = InterceptTable {
            steps: [None; INTERCEPT_MAX_CYCLE + 1],
            computed: 0,
            first: None,
        };
        t.computed = scan(b, goalie_mode, |n, s| {
            t.steps[n] = Some(s);
            if t.first.is_none() {
                t.first = Some(n);
                return full;
            }
            true
        });
        t
    }

    /// The fastest entry alone, as `compute_with(b, false, goalie_mode).first()` gives it, without
    /// building the table (the goalie's `selfStep()` every cycle).
    pub fn first_step(b: Body<'_>, goalie_mode: bool) -> Option<InterceptStep> {
        let mut first = None;
        scan(b, goalie_mode, |_, s| {
            first = Some(s);
            false
        });
        first
    }

    /// The entry for cycle `n` (1..=100), `None` if unreachable or not computed.
    pub fn at(&self, n: usize) -> Option<&InterceptStep> {
        self.steps.get(n).and_then(|s| s.as_ref())
    }

    /// The fastest reachable cycle, if any within the horizon.
    pub fn first(&self) -> Option<&InterceptStep> {
        self.first.and_then(|n| self.at(n))
    }

    /// Cycles the table covers (the prediction stops early for a ball leaving the pitch).
    pub fn len(&self) -> usize {
        self.computed
    }

    /// `true` when no cycle was computed.
    pub fn is_empty(&self) -> bool {
        self.computed == 0
    }
}

/// The self-intercept table's scan (see [`InterceptTable`]): each reachable cycle `n` with its
/// entry goes to `on_step`, which returns whether to go on; the value is the number of cycles
/// computed.
fn scan(
    b: Body<'_>,
    goalie_mode: bool,
    mut on_step: impl FnMut(usize, InterceptStep) -> bool,
) -> usize {
    let Body { state, cfg, me } = b;
    let use_goalie_mode = goalie_mode;
    let mut computed = 0;
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let d = ty.player_decay;
    let bd = cfg.ball.decay;
    let r_field = cfg.kickable_area(ty) - KICKABLE_BUFFER - INTERCEPT_BUFFER;
    // librcsc's goalie mode (`SelfInterceptV13`): a goalie after an opponent's touch, for a
    // ball point inside its own penalty area, controls the ball within the catchable area
    // (1.30) less a 0.15 buffer.
    let r_goalie = catchable_area(cfg) - 0.15;
    let own = -side_sign(p.id.side);
    let goalie_mode = |b: Vec2| {
        use_goalie_mode
            && p.goalie
            && own * b.x >= HALF_LENGTH - PENALTY_AREA_LENGTH
            && b.y.abs() <= PENALTY_AREA_WIDTH * 0.5
            && match state.referee.holder {
                crate::sim::state::Holder::Player(id) => id.side != p.id.side,
                crate::sim::state::Holder::Nobody => true,
            }
    };
    let r_max = if use_goalie_mode && p.goalie {
        r_field.max(r_goalie)
    } else {
        r_field
    };
    let per_power = p.effort * ty.dash_power_rate;
    let a_full = (cfg.dash.max_dash_power * per_power).min(cfg.player.player_accel_max);
    // Cumulative turn capacity (degrees) after k turn cycles.
    let mut cum_turn = [0.0; 9];
    let mut sp = p.vel.length();
    for k in 1..cum_turn.len() {
        cum_turn[k] = cum_turn[k - 1] + max_turn_deg(cfg, ty, sp);
        sp *= d;
    }
    // librcsc `SelfInterceptV13::canBackDashChase`: a backward dash is considered when the
    // ball point lies 100° or more off the body, within 5 cycles, or, for a goalie chasing an
    // opponent's ball, within 15 cycles while the ball point is within 21 m of its goal; and
    // only while the stamina after that many full back dashes (2 × 100 each) and recoveries
    // stays 205 above the recovery threshold.
    let goal_x = -side_sign(p.id.side) * HALF_LENGTH;
    let opp_ball = match state.referee.holder {
        crate::sim::state::Holder::Player(id) => id.side != p.id.side,
        crate::sim::state::Holder::Nobody => true,
    };
    let inc = ty.stamina_inc_max * p.recovery;
    let back_chase = |n: usize, w: Vec2, bp: Vec2| -> bool {
        if normalize_angle(w.angle() - p.body).abs() < 100.0 * DEG {
            return false;
        }
        if n >= 5 {
            if !(p.goalie && opp_ball) || n >= 15 {
                return false;
            }
            if bp.distance(Vec2::new(goal_x, 0.0)) > 21.0 {
                return false;
            }
        }
        let left = p.stamina + cfg.dash.min_dash_power * 2.0 * n as f64 + inc * (n as f64 - 1.0);
        left >= recover_thr_value(cfg) + 205.0
    };
    // g[m] = Σ_{q=1..m} (1 − dᵠ)/(1 − d): displacement of m full dashes ending at cycle n.
    let mut g = [0.0; INTERCEPT_MAX_CYCLE + 1];
    let mut dk = 1.0;
    let (mut bp, mut bv) = (state.ball.pos, state.ball.vel);
    let (mut cp, mut cv) = (p.pos, p.vel);
    for n in 1..=INTERCEPT_MAX_CYCLE {
        bp += bv;
        bv *= bd;
        cp += cv;
        cv *= d;
        dk *= d;
        g[n] = g[n - 1] + (1.0 - dk) / (1.0 - d);
        computed = n;
        if bp.x.abs() > HALF_LENGTH + 5.0 || bp.y.abs() > crate::sim::field::HALF_WIDTH + 5.0 {
            break;
        }
        let w = bp - cp;
        // Out of reach even with the larger radius: the same `None` as below, decided on the
        // squared distance (with a margin, so that edge cases take the exact test).
        let far = a_full * g[n] + 1e-12 + r_max;
        if w.length_squared() > far * far * (1.0 + 1e-9) {
            continue;
        }
        let r = if goalie_mode(bp) { r_goalie } else { r_field };
        let dist = w.length();
        let step = if dist <= r {
            Some(InterceptStep {
                cycle: n as u32,
                turns: 0,
                dashes: 0,
                dash_dir: 0.0,
                back: false,
                power: 0.0,
                face: p.body,
                ball: bp,
            })
        } else if dist - r > a_full * g[n] + 1e-12 {
            None
        } else {
            let mode = Mode::new(n, w, dist, r, &g, &cum_turn);
            let mut best: Option<(u32, u32, InterceptStep)> = None;
            let mut consider = |cand: Option<InterceptStep>, rank: u32| {
                if let Some(c) = cand {
                    let key = (c.steps(), rank);
                    let better = best.is_none_or(|(s, k, b)| {
                        key < (s, k) || (key == (s, k) && c.power < b.power - 1e-9)
                    });
                    if better {
                        best = Some((key.0, key.1, c));
                    }
                }
            };
            // librcsc plans either the backward chase (when allowed) or the forward one.
            let back = back_chase(n, w, bp);
            if !back {
                consider(
                    mode.plan(p.body, a_full, per_power, 0.0, true, false, bp),
                    0,
                );
            }
            if n <= 3 {
                for dir in SIDE_DASH_DIRS {
                    consider(mode.side_plan(cfg, p.body, a_full, per_power, dir, bp), 1);
                }
            }
            if back {
                consider(
                    mode.plan(p.body + PI, a_full, per_power, 0.0, true, true, bp),
                    2,
                );
            }
            best.map(|(_, _, s)| s)
        };
        if let Some(s) = step
            && !on_step(n, s)
        {
            break;
        }
    }
    computed
}

/// The side-dash directions the short-step plans try without turning, degrees from the body.
const SIDE_DASH_DIRS: [f64; 4] = [45.0, -45.0, 90.0, -90.0];

/// One cycle's geometry for the intercept modes.
struct Mode<'a> {
    n: usize,
    dist: f64,
    r: f64,
    g: &'a [f64; INTERCEPT_MAX_CYCLE + 1],
    cum_turn: &'a [f64; 9],
    /// `w.angle()`, the direction to the ball point.
    w_angle: f64,
    /// `asin(min(1, r / dist))`, the heading tolerance.
    tol: f64,
}

impl<'a> Mode<'a> {
    /// A dash `dir` degrees off the body without turning (the power scaled by the server's
    /// dash direction rate): [`Mode::plan`] along `body + dir`.
    fn side_plan(
        &self,
        cfg: &SimConfig,
        body: f64,
        a_full: f64,
        per_power: f64,
        dir: f64,
        bp: Vec2,
    ) -> Option<InterceptStep> {
        let rate = dash_dir_rate(cfg, dir);
        self.plan(
            body + dir * DEG,
            a_full * rate,
            per_power * rate,
            dir,
            false,
            false,
            bp,
        )
    }

    /// The geometry of cycle `n`. The direction to the ball point and the heading tolerance
    /// depend on `w`, `dist` and `r` only, not on the dash mode, so they are computed here once
    /// for the up to five modes [`Mode::plan`] tries (the same expressions as before, so the
    /// same values).
    fn new(
        n: usize,
        w: Vec2,
        dist: f64,
        r: f64,
        g: &'a [f64; INTERCEPT_MAX_CYCLE + 1],
        cum_turn: &'a [f64; 9],
    ) -> Mode<'a> {
        Mode {
            n,
            dist,
            r,
            g,
            cum_turn,
            w_angle: w.angle(),
            tol: (r / dist).min(1.0).asin(),
        }
    }

    /// Dashing with heading `heading` (after optional turns toward the ball point), with full-power
    /// acceleration `a_full` and acceleration `per_power` per power unit.
    #[expect(
        clippy::too_many_arguments,
        reason = "librcsc's function takes these inputs one by one"
    )]
    fn plan(
        &self,
        heading: f64,
        a_full: f64,
        per_power: f64,
        dash_dir: f64,
        allow_turn: bool,
        back: bool,
        ball: Vec2,
    ) -> Option<InterceptStep> {
        if a_full <= 0.0 {
            return None;
        }
        let phi = normalize_angle(self.w_angle - heading).abs();
        let tol = self.tol;
        let turns = if phi <= tol {
            0
        } else if !allow_turn {
            return None;
        } else {
            let need = (phi - tol) / DEG;
            (1..self.cum_turn.len()).find(|&k| self.cum_turn[k] >= need)?
        };
        if turns >= self.n {
            return None;
        }
        let rho = if turns == 0 {
            phi
        } else {
            (phi - self.cum_turn[turns] * DEG).max(0.0)
        };
        let lat = self.dist * rho.sin();
        let along = self.dist * rho.cos() - (self.r * self.r - lat * lat).max(0.0).sqrt();
        let need = along.max(0.0);
        let m = self.n - turns;
        let g = self.g;
        if a_full * g[m] < need - 1e-12 {
            return None;
        }
        // Fewest dashes (done first, then coasting): a·(g[m] − g[m − k]) ≥ need.
        let (mut lo, mut hi) = (1usize, m);
        while lo < hi {
            let k = (lo + hi) / 2;
            if a_full * (g[m] - g[m - k]) >= need - 1e-12 {
                hi = k;
            } else {
                lo = k + 1;
            }
        }
        let k = lo;
        let cover = g[m] - g[m - k];
        // librcsc's one-step prediction (`predictOneDash`) picks the power that puts the ball in
        // reach; its short and long steps (`predictTurnDashShort`, `predictLongStep`) dash at the
        // (stamina-safe) maximum power.
        let power = if cover > 0.0 && self.n == 1 {
            (need / (per_power * cover)).min(a_full / per_power)
        } else {
            a_full / per_power
        };
        let face = if turns == 0 {
            normalize_angle(heading - if back { PI } else { 0.0 } - dash_dir * DEG)
        } else if back {
            normalize_angle(self.w_angle + PI)
        } else {
            self.w_angle
        };
        Some(InterceptStep {
            cycle: self.n as u32,
            turns: turns as u32,
            dashes: k as u32,
            dash_dir,
            back,
            power,
            face,
            ball,
        })
    }
}

/// The `goalie_best` rule of librcsc's `Body_Intercept2009::getBestIntercept`
/// (`rcsc/action/body_intercept2009.cpp`, `USE_GOALIE_MODE`): a goalie whose ball was last
/// touched by an opponent takes, among its intercept candidates that need **no turn** and bring
/// the ball within half the catchable area (0.65 m) of it, at a ball point inside its penalty
/// area shrunk by 1 m (and more than 1 m inside the pitch's lines) and before `opp_min − 1`, the
/// one whose ball point is farthest from its own goal. librcsc's self cache holds several candidates per cycle (forward, backward and, for the
/// first cycles, side dashes at several powers); here each cycle offers the full-power forward
/// dash, the full-power backward dash and (for n ≤ 3) the 45°/90° side dashes, each without a
/// turn, reaching within 0.65 m. Returns the dash to send now, or `None` when no candidate
/// qualifies (then `Body_Intercept`'s other rules apply: [`intercept`]).
///
/// This is why Agent2D's goalie shuffles along its line with forward and back dashes instead of
/// turning toward the ball's path: it keeps its body across the goal (basic move), and the
/// no-turn candidates win as soon as one exists.
pub fn goalie_best_intercept(b: Body<'_>, opp_min: u32) -> Option<Command> {
    let Body { state, cfg, me } = b;
    let p = &state.players[me];
    if !p.goalie {
        return None;
    }
    // librcsc `lastKickerSide() != ourSide()`: nobody's kick counts too.
    let opp_touch = match state.referee.holder {
        Holder::Player(id) => id.side != p.id.side,
        Holder::Nobody => true,
    };
    if !opp_touch {
        return None;
    }
    let ty = ptype(cfg, p);
    let d = ty.player_decay;
    let bd = cfg.ball.decay;
    let own = -side_sign(p.id.side);
    let goal = Vec2::new(own * HALF_LENGTH, 0.0);
    let r = catchable_area(cfg) * 0.5;
    let per_power = p.effort * ty.dash_power_rate;
    let a_full = (safety_dash_power(p, cfg, cfg.dash.max_dash_power) * per_power)
        .min(cfg.player.player_accel_max);
    let a_back = (safety_dash_power(p, cfg, cfg.dash.min_dash_power).abs() * per_power)
        .min(cfg.player.player_accel_max);
    let cum_turn = [0.0; 9];
    let mut g = [0.0; INTERCEPT_MAX_CYCLE + 1];
    let mut dk = 1.0;
    let (mut bp, mut bv) = (state.ball.pos, state.ball.vel);
    let (mut cp, mut cv) = (p.pos, p.vel);
    let last = (opp_min.saturating_sub(1) as usize).min(INTERCEPT_MAX_CYCLE);
    let mut best: Option<(f64, Command)> = None;
    for n in 1..last {
        bp += bv;
        bv *= bd;
        cp += cv;
        cv *= d;
        dk *= d;
        g[n] = g[n - 1] + (1.0 - dk) / (1.0 - d);
        // The ball point in the goalie's own frame (own goal at x = −52.5).
        let q = bp * side_sign(p.id.side);
        // `getBestIntercept` skips ball points within 1 m of the pitch's lines or outside.
        if bp.x.abs() > HALF_LENGTH - 1.0 || bp.y.abs() > crate::sim::field::HALF_WIDTH - 1.0 {
            continue;
        }
        if !(q.x < -(HALF_LENGTH - PENALTY_AREA_LENGTH) - 1.0
            && q.y.abs() < PENALTY_AREA_WIDTH * 0.5 - 1.0)
        {
            continue;
        }
        let w = bp - cp;
        let dist = w.length();
        let score = bp.distance_squared(goal);
        if best.is_some_and(|(s, _)| score <= s) {
            continue;
        }
        let cmd = if dist <= r {
            Some(Command::Turn { moment: 0.0 })
        } else {
            let mode = Mode::new(n, w, dist, r, &g, &cum_turn);
            let fwd = mode
                .plan(p.body, a_full, per_power, 0.0, false, false, bp)
                .map(|e| (e, false));
            let back = || {
                mode.plan(p.body + PI, a_back, per_power, 0.0, false, true, bp)
                    .map(|e| (e, true))
            };
            let side = || {
                (n <= 3)
                    .then(|| {
                        SIDE_DASH_DIRS.into_iter().find_map(|dir| {
                            mode.side_plan(cfg, p.body, a_full, per_power, dir, bp)
                                .map(|e| (e, false))
                        })
                    })
                    .flatten()
            };
            fwd.or_else(back).or_else(side).map(|(e, is_back)| {
                let power = if is_back { -e.power } else { e.power };
                dash_command(b, safety_dash_power(p, cfg, power), e.dash_dir)
            })
        };
        if let Some(c) = cmd {
            best = Some((score, c));
        }
    }
    best.map(|(_, c)| c)
}

/// Body_Intercept2009 (simplified, see the module doc). `None` when the ball is already kickable.
///
/// * No cycle reachable within 100: go to the ball's resting point (`go_to_point`, thr 2 m,
///   power 100).
/// * The fastest entry needs no dash (the ball comes to the player): turn toward (50.5, 0.75·y)
///   in the own frame (upfield).
/// * It needs turns: turn toward the intercept point (the back toward it in back mode).
/// * Otherwise dash with the entry's power and direction, limited so that stamina stays above the
///   recovery threshold (a `turn 0` when nothing is left).
pub fn intercept(b: Body<'_>) -> Option<Command> {
    let Body { state, cfg, me } = b;
    if is_kickable(b) {
        return None;
    }
    let p = &state.players[me];
    let ty = ptype(cfg, p);
    let table = InterceptTable::compute(b, false);
    let Some(e) = table.first() else {
        let rest = inertia_point(state.ball.pos, state.ball.vel, cfg.ball.decay, 100);
        return Some(go_to_point(b, rest, 2.0, 100.0).unwrap_or(Command::Turn { moment: 0.0 }));
    };
    if e.steps() == 0 {
        let s = side_sign(p.id.side);
        let face = Vec2::new(s * 50.5, 0.75 * p.pos.y);
        return Some(turn_to_point(p, ty, face));
    }
    if e.turns > 0 {
        let deg = normalize_angle(e.face - p.body) / DEG;
        return Some(turn_command(p, ty, deg));
    }
    let power = safety_dash_power(p, cfg, if e.back { -e.power } else { e.power });
    if power.abs() < 1e-3 {
        return Some(Command::Turn { moment: 0.0 });
    }
    Some(dash_command(b, power, e.dash_dir))
}

// ---------------------------------------------------------------------------------------------
// Kicks: single kicks, the kick table (Body_SmartKick), hold
// ---------------------------------------------------------------------------------------------
