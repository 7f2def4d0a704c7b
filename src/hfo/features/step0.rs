//! HFO's step 0 (§3.4): the features an agent sees before the trainer places anyone.

use super::*;
use crate::sim::config::SimConfig;
use crate::sim::field::HALF_WIDTH;
use crate::sim::state::{
    BallState, MatchState, PlayMode, PlayerId, PlayerState, RefereeState, Side, Vec2,
};

/// The world of HFO's step 0 (§3.4): the observer where rcssserver puts a player when it connects,
/// before HFO's trainer places anyone, and nothing else that the agent knows of.
///
/// rcssserver's connect position is x = −3·unum (left) or +3·unum (right), y = −37 (half the pitch
/// width plus 3 m), at rest, body facing its team's attack direction (0 left, π right, i.e. 0 in the
/// own frame either way), full stamina; the ball rests at the centre spot. The returned state holds
/// only the observer (index 0): the other players are not yet known to it.
///
/// Checked against the real HFO for the offense agent unum 11 (1v0, to 8e−8); the defense version
/// follows the same server code but has no oracle.
pub fn pre_placement_state(cfg: &SimConfig, side: Side, unum: u8) -> MatchState {
    let sign = match side {
        Side::Left => 1.0,
        Side::Right => -1.0,
    };
    let pos = Vec2::new(-3.0 * f64::from(unum) * sign, -HALF_WIDTH - 3.0);
    let player = PlayerState::new(PlayerId { side, unum }, false, pos, &cfg.stamina);
    MatchState {
        time: 0,
        play_mode: PlayMode::BeforeKickOff,
        ball: BallState::default(),
        players: vec![player],
        referee: RefereeState::default(),
    }
}

/// HFO's step-0 observation (the first of a run) for an agent `side`/`unum` with `teammates` and
/// `opponents` slots: the features of [`pre_placement_state`] with every other player invalid
/// (low level: zero blocks, unums −1; high level: −2 slots, index 9 = +1 when O > 0) and the
/// last-action flag −1.
///
/// Not reproduced (§3.4): with opponents, the real HFO's high-level index 8 (open goal angle) at
/// step 0 is narrowed by an opponent the agent knows of but does not list, at a position no
/// recording shows; here no opponent narrows it (the 1v0 value).
pub fn step0_features(
    set: FeatureSet,
    cfg: &SimConfig,
    side: Side,
    unum: u8,
    teammates: usize,
    opponents: usize,
    out: &mut Vec<f32>,
) {
    let state = pre_placement_state(cfg, side, unum);
    let view = View::new(&state, cfg, 0);
    match set {
        FeatureSet::Low => fill_low(&view, teammates, opponents, false, out),
        FeatureSet::High => fill_high(&view, teammates, opponents, false, out),
        FeatureSet::Gtb | FeatureSet::Btg | FeatureSet::Bgopp => fill_thesis(&view, set, out),
    }
}

/// [`step0_features`] of `set` for the usual first offense agent (left, unum 11).
pub fn step0_first_offense(
    set: FeatureSet,
    cfg: &SimConfig,
    teammates: usize,
    opponents: usize,
    out: &mut Vec<f32>,
) {
    step0_features(set, cfg, Side::Left, 11, teammates, opponents, out);
}
