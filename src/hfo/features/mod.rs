//! HFO's state features: the low-level vector (58 + 9T + 9O + 1 values) and the high-level vector
//! (10 + 6T + 3O + 2 values) that `HFOEnvironment::getState()` returns, as pure functions of a
//! [`MatchState`] (spec: `shared/spec/hfo.md` §3–4, checked against the real HFO in §3.4); and
//! the thesis' (seed 004) small sets S^gtb, S^btg, S^bgopp in metres (`thesis.rs`).
//!
//! # How it works
//! 1. **Own frame.** librcsc reports the world in the observer's *team* frame. The offense (left
//!    team) sees rcssserver's frame unchanged; a defense agent (right team) sees it rotated by 180°:
//!    positions and velocities negated, body angles + π. [`extract`] first copies
//!    the observer, the ball and every other player into that frame, on the stack.
//! 2. **Full state.** HFO research runs `--fullstate`, so every position, velocity and body angle is
//!    known exactly: all validity flags are +1 and every player present in the state is valid.
//!    Velocities are the state's stored, post-decay values (what the server sends).
//! 3. **Ordering.** Teammates (own side except the observer) and opponents (the other side) are
//!    sorted nearest-first by distance from the observer (librcsc's `teammatesFromSelf`), ties in
//!    state order. The slot counts are T = own-team players − 1 and O = other-team players.
//! 4. **Encodings** (§3.1): `norm(v, lo, hi)` clamps then maps linearly to [−1, 1]; flags are ±1;
//!    an angle is `sin, cos`; `prox(d, dmax) = 2·(1 − clamp(d/dmax, 0, 1)) − 1`; a landmark is the
//!    sin/cos of its bearing relative to the body plus `prox(distance, 85.908)`. The direction of
//!    a zero vector is 0 (§3.4). Values are computed in `f64` and stored as `f32`.
//! 5. **Low level** (§3.2): self block (0–12; kickable uses librcsc's buffered radius
//!    `kickable_area − 0.055` = 1.03 m, frozen = `tackle_cycles > 0`, collision flags from
//!    [`crate::sim::state::CycleFlags`]), eleven fixed landmarks (13–45), four out-of-bounds
//!    proximities (46–49), the ball (50–57), then T teammate and O opponent blocks of 8, T + O
//!    uniform numbers (`unum/100`, −1 when missing) and the last-action flag. A player fills a block
//!    only if its x in the *own frame* is > 0 (see the defense quirk below); missing blocks are 0.
//! 6. **High level** (§4): positions normalised in the box x ∈ [−5.25, 57.75] (offense) or
//!    [−57.75, 5.25] (defense), y ∈ [−37.4, 37.4]; distances by maxR = 85.908; invalid = −2.
//! 7. **Open angles** (§4): a list of gaps starts as one window; every opponent closer than the
//!    window's distance limit removes `[c − h, c + h]` (c its direction, h = atan2(1.085/2, d)); the
//!    answer is the widest remaining gap, no wrap-around. Gaps of width ≤ 0, which HFO keeps but
//!    which can never become positive again, are dropped, so ≤ 1 + opponents gaps live in a fixed
//!    array.
//! 8. **Step 0** (§3.4): HFO's first observation of a run shows the world before the trainer
//!    placed anyone — see [`pre_placement_state`] and [`step0_features`].
//! 9. **No allocation**: everything lives in fixed arrays sized for 22 players; `out` is cleared and
//!    refilled, so it only allocates the first time.
//!
//! # HFO quirks reproduced on purpose
//! * **Defense player-block filter** (§3.2): the low-level player blocks and unum slots take only
//!   players with x > 0 *in the observer's own frame*. For a defense agent the HFO half is x < 0 in
//!   its frame, so attackers and fellow defenders inside the HFO half are left out (zeros, unum −1);
//!   only players that strayed past the halfway line appear. The high-level features do not filter.
//! * The low-level landmarks and the high-level open goal angle (index 8) always use the goal at
//!   x = +52.5 *of the own frame*: for a defense agent that is the goal it attacks, not the one it
//!   defends. High-level 6/7 use the defended goal (x = −52.5 in the own frame) for defense.
//! * High 9 (nearest opponent) is +1, not −2, when O > 0 but no opponent is present: HFO starts the
//!   search from the largest float and the normalisation clamps it.
//! * The high-level unum features are raw uniform numbers (1–11), not divided by 100.

use serde::{Deserialize, Serialize};

use crate::sim::config::SimConfig;
use crate::sim::field::{
    GOAL_HALF_WIDTH, HALF_LENGTH, HALF_WIDTH, PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH,
};
use crate::sim::state::{BallState, MatchState, PlayerState, Vec2};

mod encode;
mod high;
mod low;
mod step0;
mod thesis;
mod view;

use encode::*;
use high::*;
use low::*;
pub use step0::*;
use thesis::*;
pub use thesis::{THESIS_BOUND, thesis_count};
use view::*;

/// Which HFO feature vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FeatureSet {
    /// HFO's `LOW_LEVEL_FEATURE_SET`: 58 + 9T + 9O + 1 values, all in [−1, 1].
    #[default]
    Low,
    /// HFO's `HIGH_LEVEL_FEATURE_SET`: 10 + 6T + 3O + 2 values, −2 marks an invalid value.
    High,
    /// The thesis' go-to-ball set S^gtb (seed 004 §3.3.1): agent − ball, 2 values in metres.
    Gtb,
    /// The thesis' ball-to-goal set S^btg: agent and ball positions (m) and kickable (0/1), 5 values.
    Btg,
    /// The thesis' ball-to-goal-with-opponent set S^bgopp: S^btg and the opponent's position, 7 values.
    Bgopp,
}

impl FeatureSet {
    /// Every feature set's CLI name (`--obs`).
    pub const NAMES: [&'static str; 5] = ["low", "high", "gtb", "btg", "bgopp"];

    /// Parses a CLI name (`low`, `high`, `gtb`, `btg`, `bgopp`).
    pub fn parse(s: &str) -> Option<FeatureSet> {
        Some(match s {
            "low" => FeatureSet::Low,
            "high" => FeatureSet::High,
            "gtb" => FeatureSet::Gtb,
            "btg" => FeatureSet::Btg,
            "bgopp" => FeatureSet::Bgopp,
            _ => return None,
        })
    }
}

/// One feature's index, name and value range (for docs, the CLI and observation specs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureInfo {
    /// Position in the feature vector.
    pub index: usize,
    /// Snake-case name, e.g. `goal_center_sin`, `teammate1_x`.
    pub name: String,
    /// Smallest value the feature can take (−2 where HFO's invalid marker can appear).
    pub min: f32,
    /// Largest value the feature can take.
    pub max: f32,
}

/// Most players a match can hold (two teams of 11); the fixed scratch arrays are this long.
pub const MAX_PLAYERS: usize = 22;
/// Low-level values before the player blocks (`num_basic_features`).
pub const LOW_BASIC_FEATURES: usize = 58;
/// Low-level values per player block.
pub const LOW_FEATURES_PER_PLAYER: usize = 8;
/// High-level values before the teammate slots.
pub const HIGH_BASIC_FEATURES: usize = 10;
/// High-level values per teammate.
pub const HIGH_FEATURES_PER_TEAMMATE: usize = 6;
/// High-level values per opponent.
pub const HIGH_FEATURES_PER_OPPONENT: usize = 3;
/// HFO's invalid-value marker in the high-level set.
pub const FEAT_INVALID: f32 = -2.0;
/// Distance normaliser `maxHFODist = √(52.5² + 68²)` m (landmarks, high-level distances).
pub const MAX_HFO_DIST: f64 = 85.908_381_430_451_83;
/// Observed self-speed maximum used as normaliser, m/cycle.
pub const SELF_SPEED_MAX: f64 = 0.46;
/// Observed other-player speed maximum used as normaliser, m/cycle.
pub const PLAYER_SPEED_MAX: f64 = 0.75;
/// Observed ball-speed maximum used as normaliser, m/cycle.
pub const BALL_SPEED_MAX: f64 = 5.0;
/// Stamina normaliser.
pub const STAMINA_MAX: f64 = 8000.0;
pub use crate::skills::KICKABLE_BUFFER;
/// The open-goal-angle search's distance limit (HFO passes 99999).
const GOAL_ANGLE_MAX_DIST: f64 = 99_999.0;
/// Gap capacity of the open-angle search: at most one gap more than the opponents processed.
const MAX_GAPS: usize = MAX_PLAYERS + 2;

/// The eleven low-level landmarks in the own frame, in feature order (§3.2, indices 13–45).
const LANDMARKS: [(&str, Vec2); 11] = [
    ("goal_center", Vec2::new(HALF_LENGTH, 0.0)),
    ("goal_post_top", Vec2::new(HALF_LENGTH, -GOAL_HALF_WIDTH)),
    ("goal_post_bottom", Vec2::new(HALF_LENGTH, GOAL_HALF_WIDTH)),
    (
        "penalty_box_center",
        Vec2::new(HALF_LENGTH - PENALTY_AREA_LENGTH, 0.0),
    ),
    (
        "penalty_box_top",
        Vec2::new(HALF_LENGTH - PENALTY_AREA_LENGTH, -PENALTY_AREA_WIDTH / 2.0),
    ),
    (
        "penalty_box_bottom",
        Vec2::new(HALF_LENGTH - PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH / 2.0),
    ),
    ("center_field", Vec2::new(0.0, 0.0)),
    ("corner_top_left", Vec2::new(0.0, -HALF_WIDTH)),
    ("corner_top_right", Vec2::new(HALF_LENGTH, -HALF_WIDTH)),
    ("corner_bottom_right", Vec2::new(HALF_LENGTH, HALF_WIDTH)),
    ("corner_bottom_left", Vec2::new(0.0, HALF_WIDTH)),
];

/// Names of the eight values of a low-level player block.
const PLAYER_BLOCK: [&str; LOW_FEATURES_PER_PLAYER] = [
    "sin",
    "cos",
    "proximity",
    "body_sin",
    "body_cos",
    "speed",
    "vel_sin",
    "vel_cos",
];

/// Number of values of a feature set for `teammates` (T) and `opponents` (O) slots.
pub fn feature_count(set: FeatureSet, teammates: usize, opponents: usize) -> usize {
    if let Some(n) = thesis_count(set) {
        return n;
    }
    match set {
        FeatureSet::Low => {
            LOW_BASIC_FEATURES + (LOW_FEATURES_PER_PLAYER + 1) * (teammates + opponents) + 1
        }
        FeatureSet::High => {
            HIGH_BASIC_FEATURES
                + HIGH_FEATURES_PER_TEAMMATE * teammates
                + HIGH_FEATURES_PER_OPPONENT * opponents
                + 2
        }
        FeatureSet::Gtb | FeatureSet::Btg | FeatureSet::Bgopp => 0,
    }
}

/// HFO's slot counts for the observer `me`: (T, O) = (own-team players − 1, other-team players).
///
/// # Panics
/// If `me` is not an index into `state.players`.
pub fn slot_counts(state: &MatchState, me: usize) -> (usize, usize) {
    let side = state.players[me].id.side;
    let own = state.players.iter().filter(|p| p.id.side == side).count();
    (own - 1, state.players.len() - own)
}

/// HFO's `kickable` feature: librcsc's full-state test, [`crate::skills::ball_kickable`].
pub fn kickable(player: &PlayerState, ball: &BallState, cfg: &SimConfig) -> bool {
    crate::skills::ball_kickable(player, ball.pos, cfg)
}

/// The feature vector of player `me` (index into `state.players`): the low-level set (§3.2) or
/// the high-level set (§4), chosen by `set`.
///
/// `last_action_ok` is HFO's last-action status (§5.6, §3.4: Dash/Turn true unless frozen, NOOP
/// false, Kick true iff the ball was kickable, false at step 0). `out` is cleared and filled with
/// [`feature_count`]`(set, T, O)` values, T and O from [`slot_counts`].
///
/// # Panics
/// If `me` is not an index into `state.players`.
pub fn extract(
    set: FeatureSet,
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    last_action_ok: bool,
    out: &mut Vec<f32>,
) {
    let (t, o) = slot_counts(state, me);
    let view = View::new(state, cfg, me);
    match set {
        FeatureSet::Low => fill_low(&view, t, o, last_action_ok, out),
        FeatureSet::High => fill_high(&view, t, o, last_action_ok, out),
        FeatureSet::Gtb | FeatureSet::Btg | FeatureSet::Bgopp => fill_thesis(&view, set, out),
    }
}

/// Names and ranges of every value of a feature set, in vector order.
pub fn feature_names(set: FeatureSet, teammates: usize, opponents: usize) -> Vec<FeatureInfo> {
    let mut v: Vec<FeatureInfo> = Vec::with_capacity(feature_count(set, teammates, opponents));
    let mut add = |name: String, min: f32, max: f32| {
        let index = v.len();
        v.push(FeatureInfo {
            index,
            name,
            min,
            max,
        });
    };
    match set {
        FeatureSet::Low => {
            for name in [
                "self_pos_valid",
                "self_vel_valid",
                "self_vel_rel_angle_sin",
                "self_vel_rel_angle_cos",
                "self_speed",
                "self_body_sin",
                "self_body_cos",
                "self_stamina",
                "self_frozen",
                "self_collides_ball",
                "self_collides_player",
                "self_collides_post",
                "self_kickable",
            ] {
                add(name.into(), -1.0, 1.0);
            }
            for (lm, _) in LANDMARKS {
                for part in ["sin", "cos", "proximity"] {
                    add(format!("{lm}_{part}"), -1.0, 1.0);
                }
            }
            for edge in ["left", "right", "top", "bottom"] {
                add(format!("oob_{edge}_proximity"), -1.0, 1.0);
            }
            for name in [
                "ball_pos_valid",
                "ball_sin",
                "ball_cos",
                "ball_proximity",
                "ball_vel_valid",
                "ball_speed",
                "ball_vel_sin",
                "ball_vel_cos",
            ] {
                add(name.into(), -1.0, 1.0);
            }
            for (who, n) in [("teammate", teammates), ("opponent", opponents)] {
                for k in 1..=n {
                    for part in PLAYER_BLOCK {
                        add(format!("{who}{k}_{part}"), -1.0, 1.0);
                    }
                }
            }
            for (who, n) in [("teammate", teammates), ("opponent", opponents)] {
                for k in 1..=n {
                    add(format!("{who}{k}_unum"), -1.0, 1.0);
                }
            }
            add("last_action_ok".into(), -1.0, 1.0);
        }
        FeatureSet::High => {
            for name in [
                "self_x",
                "self_y",
                "self_body",
                "ball_x",
                "ball_y",
                "self_kickable",
                "goal_center_dist",
                "goal_center_angle",
                "goal_open_angle",
            ] {
                add(name.into(), -1.0, 1.0);
            }
            let (opp_min, opp_max) = if opponents > 0 {
                (-1.0, 1.0)
            } else {
                (FEAT_INVALID, FEAT_INVALID)
            };
            add("nearest_opponent_dist".into(), opp_min, opp_max);
            for k in 1..=teammates {
                add(format!("teammate{k}_goal_open_angle"), FEAT_INVALID, 1.0);
            }
            for k in 1..=teammates {
                let max = if opponents > 0 { 1.0 } else { FEAT_INVALID };
                add(
                    format!("teammate{k}_nearest_opponent_dist"),
                    FEAT_INVALID,
                    max,
                );
            }
            for k in 1..=teammates {
                add(format!("teammate{k}_pass_angle"), FEAT_INVALID, 1.0);
            }
            for (who, n) in [("teammate", teammates), ("opponent", opponents)] {
                for k in 1..=n {
                    add(format!("{who}{k}_x"), FEAT_INVALID, 1.0);
                    add(format!("{who}{k}_y"), FEAT_INVALID, 1.0);
                    add(format!("{who}{k}_unum"), FEAT_INVALID, 11.0);
                }
            }
            add("last_action_ok".into(), -1.0, 1.0);
            add("self_stamina".into(), -1.0, 1.0);
        }
        FeatureSet::Gtb | FeatureSet::Btg | FeatureSet::Bgopp => {
            for name in thesis_names(set) {
                let (lo, hi) = if *name == "self_kickable" {
                    (0.0, 1.0)
                } else {
                    (-THESIS_BOUND, THESIS_BOUND)
                };
                add((*name).into(), lo, hi);
            }
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::Rng;
    use crate::sim::Vec2Ext;
    use crate::sim::state::normalize_angle;
    use crate::sim::state::{PlayMode, PlayerId, RefereeState, Side};
    use std::f64::consts::{FRAC_PI_4, PI};

    const EPS: f32 = 1e-6;

    /// A field player at (x, y) with the default stamina and its side's default body angle.
    pub(super) fn player_at(side: Side, unum: u8, x: f64, y: f64) -> PlayerState {
        let cfg = SimConfig::default();
        PlayerState::new(
            PlayerId { side, unum },
            false,
            Vec2::new(x, y),
            &cfg.stamina,
        )
    }

    fn player(side: Side, unum: u8, x: f64, y: f64, body: f64) -> PlayerState {
        let mut p = player_at(side, unum, x, y);
        p.body = body;
        p
    }

    /// Play-on at cycle 1 with `players` and the ball at rest at `ball`.
    pub(super) fn world(players: Vec<PlayerState>, ball: Vec2) -> MatchState {
        MatchState {
            time: 1,
            play_mode: PlayMode::PlayOn,
            ball: BallState {
                pos: ball,
                vel: Vec2::ZERO,
            },
            players,
            referee: RefereeState::default(),
        }
    }

    /// Feature set `set` of player `me` (default config, `valid` true).
    pub(super) fn features(set: FeatureSet, state: &MatchState, me: usize) -> Vec<f32> {
        let mut out = Vec::new();
        extract(set, state, &SimConfig::default(), me, true, &mut out);
        out
    }

    fn low(state: &MatchState, me: usize) -> Vec<f32> {
        features(FeatureSet::Low, state, me)
    }

    fn high(state: &MatchState, me: usize) -> Vec<f32> {
        features(FeatureSet::High, state, me)
    }

    #[track_caller]
    fn close(got: f32, want: f64) {
        assert!(
            (f64::from(got) - want).abs() < 1e-6,
            "got {got}, want {want}"
        );
    }

    fn prox_of(d: f64, dmax: f64) -> f64 {
        1.0 - 2.0 * d / dmax
    }

    #[test]
    fn counts_names_and_serde() {
        assert_eq!(feature_count(FeatureSet::Low, 0, 0), 59);
        assert_eq!(feature_count(FeatureSet::Low, 0, 1), 68);
        assert_eq!(feature_count(FeatureSet::High, 0, 0), 12);
        assert_eq!(feature_count(FeatureSet::High, 0, 1), 15);
        for set in [FeatureSet::Low, FeatureSet::High] {
            for (t, o) in [(0, 0), (0, 1), (1, 1), (2, 3), (9, 11)] {
                let names = feature_names(set, t, o);
                assert_eq!(names.len(), feature_count(set, t, o), "{set:?} {t} {o}");
                let mut seen = std::collections::HashSet::new();
                for (i, f) in names.iter().enumerate() {
                    assert_eq!(f.index, i);
                    assert!(f.min <= f.max, "{}", f.name);
                    assert!(seen.insert(f.name.clone()), "duplicate name {}", f.name);
                }
            }
        }
        let low = feature_names(FeatureSet::Low, 1, 1);
        for (i, name) in [
            (12, "self_kickable"),
            (13, "goal_center_sin"),
            (15, "goal_center_proximity"),
            (45, "corner_bottom_left_proximity"),
            (46, "oob_left_proximity"),
            (53, "ball_proximity"),
            (57, "ball_vel_cos"),
            (58, "teammate1_sin"),
            (66, "opponent1_sin"),
            (74, "teammate1_unum"),
            (75, "opponent1_unum"),
            (76, "last_action_ok"),
        ] {
            assert_eq!(low[i].name, name);
        }
        let high = feature_names(FeatureSet::High, 1, 1);
        for (i, name) in [
            (8, "goal_open_angle"),
            (9, "nearest_opponent_dist"),
            (10, "teammate1_goal_open_angle"),
            (11, "teammate1_nearest_opponent_dist"),
            (12, "teammate1_pass_angle"),
            (13, "teammate1_x"),
            (15, "teammate1_unum"),
            (16, "opponent1_x"),
            (19, "last_action_ok"),
            (20, "self_stamina"),
        ] {
            assert_eq!(high[i].name, name);
        }
        assert_eq!(serde_json::to_string(&FeatureSet::Low).unwrap(), "\"low\"");
        assert_eq!(
            serde_json::from_str::<FeatureSet>("\"high\"").unwrap(),
            FeatureSet::High
        );
    }

    #[test]
    fn landmarks_bearing_and_proximity() {
        let s = world(
            vec![player(Side::Left, 11, 36.0, 0.0, 0.0)],
            Vec2::new(36.0, 0.0),
        );
        let f = low(&s, 0);
        // Goal centre straight ahead at 16.5 m.
        close(f[13], 0.0);
        close(f[14], 1.0);
        close(f[15], prox_of(16.5, MAX_HFO_DIST));
        // Top post (52.5, −7.01): up and ahead.
        let a = (-7.01f64).atan2(16.5);
        close(f[16], a.sin());
        close(f[17], a.cos());
        close(f[18], prox_of(16.5f64.hypot(7.01), MAX_HFO_DIST));
        // Standing on the penalty-box centre: zero vector, bearing 0, proximity +1.
        close(f[22], 0.0);
        close(f[23], 1.0);
        close(f[24], 1.0);
        // Penalty-box top (36, −20.16) is straight "up": bearing −90°.
        close(f[25], -1.0);
        close(f[26], 0.0);
        close(f[27], prox_of(20.16, MAX_HFO_DIST));
        // Centre field behind.
        close(f[31], 0.0);
        close(f[32], -1.0);
        close(f[33], prox_of(36.0, MAX_HFO_DIST));
        // Ball on the player: bearing 0, proximity +1.
        close(f[51], 0.0);
        close(f[52], 1.0);
        close(f[53], 1.0);

        // Facing +y ("down"): the goal is 90° to the left, the bottom box corner straight ahead.
        let s = world(
            vec![player(Side::Left, 11, 36.0, 0.0, PI / 2.0)],
            Vec2::ZERO,
        );
        let f = low(&s, 0);
        close(f[13], -1.0);
        close(f[14], 0.0);
        close(f[28], 0.0);
        close(f[29], 1.0);
        close(f[5], 1.0);
        close(f[6], 0.0);

        // Beyond maxHFODist the proximity saturates at −1.
        let s = world(vec![player(Side::Left, 11, -30.0, 34.0, 0.0)], Vec2::ZERO);
        let f = low(&s, 0);
        close(f[39], -1.0); // corner top right, 106.9 m away
    }

    #[test]
    fn out_of_bounds_proximities() {
        let s = world(vec![player(Side::Left, 11, 10.0, -20.0, 0.0)], Vec2::ZERO);
        let f = low(&s, 0);
        close(f[46], prox_of(10.0, 57.75));
        close(f[47], prox_of(42.5, 57.75));
        close(f[48], prox_of(14.0, 71.4));
        close(f[49], prox_of(54.0, 71.4));
        // Past the halfway line the left distance is clamped at 0: +1.
        let s = world(vec![player(Side::Left, 11, -10.0, 0.0, 0.0)], Vec2::ZERO);
        close(low(&s, 0)[46], 1.0);
    }

    #[test]
    fn self_and_ball_blocks() {
        let cfg = SimConfig::default();
        let mut p = player(Side::Left, 11, 20.0, 0.0, 1.0);
        p.stamina = 4000.0;
        let mut s = world(vec![p], Vec2::new(30.0, 0.0));
        let f = low(&s, 0);
        // At rest: velocity direction 0, so 2/3 are the sin/cos of the body angle (§3.4).
        close(f[2], 1.0f64.sin());
        close(f[3], 1.0f64.cos());
        close(f[4], -1.0);
        close(f[7], 0.0);
        for &v in &f[8..=12] {
            close(v, -1.0);
        }
        // Ball at rest: speed −1, direction 0 → sin 0, cos +1.
        close(f[54], 1.0);
        close(f[55], -1.0);
        close(f[56], 0.0);
        close(f[57], 1.0);

        s.players[0].vel = Vec2::new(0.0, 0.46);
        s.players[0].body = PI / 2.0;
        s.players[0].tackle_cycles = 3;
        s.players[0].flags.ball_collision = true;
        s.players[0].flags.post_collision = true;
        s.ball.vel = Vec2::new(0.0, -2.5);
        let f = low(&s, 0);
        close(f[2], 0.0);
        close(f[3], 1.0);
        close(f[4], 1.0);
        close(f[8], 1.0);
        close(f[9], 1.0);
        close(f[10], -1.0);
        close(f[11], 1.0);
        close(f[55], 0.0);
        close(f[56], -1.0);
        close(f[57], 0.0);

        // Kickable at librcsc's 1.03 m, not the server's 1.085 m.
        for (gap, want) in [(1.02, 1.0), (1.04, -1.0), (1.08, -1.0)] {
            s.ball.pos = Vec2::new(20.0 + gap, 0.0);
            assert_eq!(
                kickable(&s.players[0], &s.ball, &cfg),
                want > 0.0,
                "gap {gap}"
            );
            close(low(&s, 0)[12], want);
            close(high(&s, 0)[5], want);
        }
    }

    /// A 3v2 state: agent l11 at (20, 0); l9 at 7.07 m, l7 at 10 m; r2 at 3.6 m, r1 at 32.5 m.
    fn three_v_two() -> MatchState {
        let mut l9 = player(Side::Left, 9, 25.0, 5.0, 0.5);
        l9.vel = Vec2::new(0.3, 0.4);
        let players = vec![
            player(Side::Left, 7, 30.0, 0.0, 0.0),
            l9,
            player(Side::Left, 11, 20.0, 0.0, 0.0),
            player(Side::Right, 1, 52.5, 0.0, PI),
            player(Side::Right, 2, 22.0, -3.0, PI),
        ];
        world(players, Vec2::new(21.0, 0.0))
    }

    #[test]
    fn player_blocks_nearest_first() {
        let s = three_v_two();
        assert_eq!(slot_counts(&s, 2), (2, 2));
        let f = low(&s, 2);
        assert_eq!(f.len(), 58 + 9 * 4 + 1);
        // Teammate 1 = l9 (nearest): bearing 45°, body 0.5, speed 0.5, velocity direction (0.6, 0.8).
        let r = 0.5f64.sqrt();
        close(f[58], r);
        close(f[59], r);
        close(f[60], prox_of(50f64.sqrt(), MAX_HFO_DIST));
        close(f[61], 0.5f64.sin());
        close(f[62], 0.5f64.cos());
        close(f[63], 2.0 * 0.5 / 0.75 - 1.0);
        close(f[64], 0.8);
        close(f[65], 0.6);
        // Teammate 2 = l7 straight ahead, at rest: velocity direction 0.
        close(f[66], 0.0);
        close(f[67], 1.0);
        close(f[68], prox_of(10.0, MAX_HFO_DIST));
        close(f[71], -1.0);
        close(f[72], 0.0);
        close(f[73], 1.0);
        // Opponent 1 = r2 (nearest), body π; opponent 2 = the goalie.
        let a = (-3.0f64).atan2(2.0);
        close(f[74], a.sin());
        close(f[75], a.cos());
        close(f[78], -1.0);
        close(f[82], 0.0);
        close(f[83], 1.0);
        close(f[84], prox_of(32.5, MAX_HFO_DIST));
        // Unums nearest-first, /100, then the last-action flag.
        close(f[90], 0.09);
        close(f[91], 0.07);
        close(f[92], 0.02);
        close(f[93], 0.01);
        close(f[94], 1.0);

        let h = high(&s, 2);
        assert_eq!(h.len(), 10 + 6 * 2 + 3 * 2 + 2);
        close(h[9], 2.0 * 13f64.sqrt() / MAX_HFO_DIST - 1.0);
        // Teammate x, y, raw unum: l9 then l7; opponents r2 then r1.
        close(h[16], 2.0 * (25.0 + 5.25) / 63.0 - 1.0);
        close(h[17], 5.0 / 37.4);
        close(h[18], 9.0);
        close(h[21], 7.0);
        close(h[22], 2.0 * (22.0 + 5.25) / 63.0 - 1.0);
        close(h[24], 2.0);
        close(h[27], 1.0);
        // l7's nearest opponent is r2 at √73.
        close(h[13], 2.0 * 73f64.sqrt() / MAX_HFO_DIST - 1.0);
    }

    #[test]
    fn player_block_needs_positive_x_but_high_level_does_not() {
        let s = world(
            vec![
                player(Side::Left, 7, -0.1, 0.0, 0.0),
                player(Side::Left, 11, 10.0, 0.0, 0.0),
            ],
            Vec2::new(5.0, 0.0),
        );
        let f = low(&s, 1);
        assert_eq!(f.len(), 58 + 9 + 1);
        assert!(f[58..66].iter().all(|&v| v == 0.0));
        close(f[66], -1.0);
        let h = high(&s, 1);
        close(h[13], 2.0 * (-0.1 + 5.25) / 63.0 - 1.0);
        close(h[15], 7.0);
        // T = 1, O = 0: the teammate's nearest-opponent slot is invalid.
        close(h[9], -2.0);
        close(h[11], -2.0);
    }

    #[test]
    fn open_goal_angle_with_a_goalie_in_the_mouth() {
        let post = 7.01f64.atan2(12.5);
        let h_w = 0.5425f64.atan2(12.5);
        let me = || player(Side::Left, 11, 40.0, 0.0, 0.0);
        // Empty goal.
        let s = world(vec![me()], Vec2::ZERO);
        close(high(&s, 0)[8], 2.0 * (2.0 * post) / PI - 1.0);
        // Goalie on the goal line in the middle: two gaps of post − h.
        let s = world(
            vec![me(), player(Side::Right, 1, 52.5, 0.0, PI)],
            Vec2::ZERO,
        );
        let h = high(&s, 0);
        close(h[8], 2.0 * (post - h_w) / PI - 1.0);
        close(h[9], 2.0 * 12.5 / MAX_HFO_DIST - 1.0);
        // Goalie 3 m toward the bottom post: the top gap is the larger.
        let s = world(
            vec![me(), player(Side::Right, 1, 52.5, 3.0, PI)],
            Vec2::ZERO,
        );
        let c = 3.0f64.atan2(12.5);
        let hw = 0.5425f64.atan2(12.5f64.hypot(3.0));
        close(high(&s, 0)[8], 2.0 * (c - hw + post) / PI - 1.0);
        // An opponent behind the player does not narrow the goal.
        let s = world(
            vec![me(), player(Side::Right, 2, 30.0, 0.0, PI)],
            Vec2::ZERO,
        );
        close(high(&s, 0)[8], 2.0 * (2.0 * post) / PI - 1.0);
    }

    #[test]
    fn pass_angle_is_narrowed_only_by_nearer_opponents() {
        let me = || player(Side::Left, 11, 40.0, 0.0, 0.0);
        let mate = || player(Side::Left, 7, 50.0, 0.0, 0.0);
        // Opponent between the two at 5 m: window ±45° minus its half-width.
        let s = world(
            vec![mate(), me(), player(Side::Right, 2, 45.0, 0.0, PI)],
            Vec2::ZERO,
        );
        let hw = 0.5425f64.atan2(5.0);
        close(high(&s, 1)[12], 2.0 * (FRAC_PI_4 - hw) / PI - 1.0);
        // Opponent beyond the teammate: the whole 90° window, normalised to 0.
        let s = world(
            vec![mate(), me(), player(Side::Right, 2, 55.0, 0.0, PI)],
            Vec2::ZERO,
        );
        close(high(&s, 1)[12], 0.0);
    }

    #[test]
    fn defense_sees_the_world_rotated() {
        // Defender r2 at (40, 10) facing +y in the server frame; attacker l11 at (45, 0).
        let s = world(
            vec![
                player(Side::Left, 11, 45.0, 0.0, 0.0),
                player(Side::Right, 2, 40.0, 10.0, PI / 2.0),
            ],
            Vec2::new(45.0, 5.0),
        );
        let f = low(&s, 1);
        // Own frame: self (−40, −10), body −90°; ball (−45, −5).
        close(f[5], -1.0);
        close(f[6], 0.0);
        let hyp = 92.5f64.hypot(10.0);
        close(f[13], 92.5 / hyp);
        close(f[14], -10.0 / hyp);
        let r = 0.5f64.sqrt();
        close(f[51], -r);
        close(f[52], -r);
        close(f[46], 1.0);
        // The quirk: the attacker is at x = −45 in the defender's frame, so it is not listed.
        assert!(f[58..66].iter().all(|&v| v == 0.0));
        close(f[66], -1.0);
        let h = high(&s, 1);
        close(h[0], 2.0 * (-40.0 + 57.75) / 63.0 - 1.0);
        close(h[1], -10.0 / 37.4);
        close(h[2], -0.5);
        close(h[3], 2.0 * (-45.0 + 57.75) / 63.0 - 1.0);
        close(h[4], -5.0 / 37.4);
        // Distance and direction to the defended goal (−52.5, 0) of the own frame.
        close(h[6], 2.0 * 12.5f64.hypot(10.0) / MAX_HFO_DIST - 1.0);
        close(h[7], 10.0f64.atan2(-12.5) / PI);
        // The high level lists the attacker.
        close(h[10], 2.0 * (-45.0 + 57.75) / 63.0 - 1.0);
        close(h[12], 11.0);
    }

    #[test]
    fn defense_frame_equals_offense_of_the_mirrored_world() {
        let mut rng = Rng::from_key(5);
        for _ in 0..50 {
            let s = random_state(&mut rng);
            let me = rng.below(s.players.len() as u64) as usize;
            let mut m = s.clone();
            for p in &mut m.players {
                p.pos = -p.pos;
                p.vel = -p.vel;
                p.body = normalize_angle(p.body + PI);
                p.id.side = match p.id.side {
                    Side::Left => Side::Right,
                    Side::Right => Side::Left,
                };
            }
            m.ball.pos = -m.ball.pos;
            m.ball.vel = -m.ball.vel;
            let (a, b) = (low(&s, me), low(&m, me));
            assert_eq!(a.len(), b.len());
            for i in 0..a.len() {
                assert!(
                    (a[i] - b[i]).abs() < 1e-5,
                    "index {i}: {} vs {}",
                    a[i],
                    b[i]
                );
            }
        }
    }

    #[test]
    fn step0_observation() {
        let cfg = SimConfig::default();
        let s = pre_placement_state(&cfg, Side::Left, 11);
        assert_eq!(s.players[0].pos, Vec2::new(-33.0, -37.0));
        let s = pre_placement_state(&cfg, Side::Right, 1);
        assert_eq!(s.players[0].pos, Vec2::new(3.0, -37.0));
        let mut f = Vec::new();
        step0_features(FeatureSet::Low, &cfg, Side::Right, 1, 0, 1, &mut f);
        // Own frame: (−3, 37), body 0.
        close(f[5], 0.0);
        close(f[6], 1.0);
        close(f[48], prox_of(34.0 + 37.0, 71.4));
        close(f[49], 1.0);

        let mut base = Vec::new();
        step0_first_offense(FeatureSet::Low, &cfg, 0, 0, &mut base);
        step0_first_offense(FeatureSet::Low, &cfg, 1, 1, &mut f);
        assert_eq!(f.len(), 77);
        assert_eq!(&f[..58], &base[..58]);
        assert!(f[58..74].iter().all(|&v| v == 0.0));
        assert_eq!(&f[74..], &[-1.0, -1.0, -1.0]);

        step0_first_offense(FeatureSet::High, &cfg, 0, 0, &mut base);
        close(base[9], -2.0);
        step0_first_offense(FeatureSet::High, &cfg, 1, 1, &mut f);
        assert_eq!(f.len(), 21);
        assert_eq!(&f[..9], &base[..9]);
        close(f[9], 1.0);
        assert!(f[10..19].iter().all(|&v| v == FEAT_INVALID));
        close(f[19], -1.0);
        close(f[20], 1.0);
    }

    fn random_state(rng: &mut Rng) -> MatchState {
        let n_left = 1 + rng.below(10) as usize;
        let n_right = rng.below(12) as usize;
        let mut players = Vec::new();
        for (side, n) in [(Side::Left, n_left), (Side::Right, n_right)] {
            for k in 0..n {
                let mut p = player(
                    side,
                    k as u8 + 1,
                    rng.uniform(-60.0, 60.0),
                    rng.uniform(-40.0, 40.0),
                    rng.uniform(-PI, PI),
                );
                p.vel = Vec2::polar(rng.uniform(0.0, 1.2), rng.uniform(-PI, PI));
                if rng.bernoulli(0.1) {
                    p.vel = Vec2::ZERO;
                }
                p.stamina = rng.uniform(0.0, 8000.0);
                p.tackle_cycles = rng.below(3) as u32;
                p.flags.ball_collision = rng.bernoulli(0.3);
                p.flags.player_collision = rng.bernoulli(0.3);
                p.flags.post_collision = rng.bernoulli(0.3);
                players.push(p);
            }
        }
        let mut s = world(
            players,
            Vec2::new(rng.uniform(-60.0, 60.0), rng.uniform(-40.0, 40.0)),
        );
        s.ball.vel = Vec2::polar(rng.uniform(0.0, 3.0), rng.uniform(-PI, PI));
        if rng.bernoulli(0.3) {
            // The ball near a random player (kickable or not).
            let k = rng.below(s.players.len() as u64) as usize;
            s.ball.pos = s.players[k].pos + Vec2::polar(rng.uniform(0.0, 2.0), 0.3);
        }
        s
    }

    #[test]
    fn random_states_stay_in_range() {
        let cfg = SimConfig::default();
        let mut rng = Rng::from_key(42);
        let mut out = Vec::new();
        for _ in 0..500 {
            let s = random_state(&mut rng);
            let me = rng.below(s.players.len() as u64) as usize;
            let (t, o) = slot_counts(&s, me);
            for set in [FeatureSet::Low, FeatureSet::High] {
                let ok = rng.bernoulli(0.5);
                extract(set, &s, &cfg, me, ok, &mut out);
                let names = feature_names(set, t, o);
                assert_eq!(out.len(), names.len());
                for (v, info) in out.iter().zip(&names) {
                    assert!(v.is_finite(), "{}", info.name);
                    if set == FeatureSet::Low {
                        assert!((-1.0..=1.0).contains(v), "{} = {v}", info.name);
                    } else {
                        assert!(
                            *v >= info.min - EPS && *v <= info.max + EPS,
                            "{} = {v} outside [{}, {}]",
                            info.name,
                            info.min,
                            info.max
                        );
                        assert!(
                            (-1.0..=1.0).contains(v) || *v == FEAT_INVALID || v.fract() == 0.0,
                            "{} = {v}",
                            info.name
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn steady_state_does_not_reallocate() {
        let cfg = SimConfig::default();
        let s = three_v_two();
        let mut out = Vec::new();
        extract(FeatureSet::Low, &s, &cfg, 2, true, &mut out);
        let (ptr, cap) = (out.as_ptr(), out.capacity());
        for _ in 0..10 {
            extract(FeatureSet::Low, &s, &cfg, 2, false, &mut out);
            extract(FeatureSet::High, &s, &cfg, 2, false, &mut out);
        }
        assert_eq!((out.as_ptr(), out.capacity()), (ptr, cap));
    }
}
