//! Typed simulation parameters: rcssserver 15.2.2 defaults as HFO runs them, with units.
//!
//! # How it works
//! 1. [`SimConfig`] groups the server parameters by owner (ball, player types, dash, kick, tackle,
//!    catch, stamina, noise, HFO referee, collision backend). Every field has its rcssserver default
//!    and its source line in `serverparam.cpp` (see `shared/spec/physics.md`).
//! 2. Every struct is `Default + Serialize + Deserialize` with `#[serde(default)]`, so a TOML file only
//!    names what it changes. [`SimConfig::from_toml_str`] parses and then [`SimConfig::validate`]s.
//! 3. There is no global parameter object: the config is passed by reference into the step.
//!
//! Units: distances m, velocities m/cycle, accelerations m/cycle², angles degrees (as on the wire),
//! one cycle = 100 ms.

use serde::{Deserialize, Serialize};

use crate::sim::SimError;

/// Ball parameters (`serverparam.cpp:131-137`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BallParams {
    /// Radius, m. Default 0.085.
    pub size: f64,
    /// Velocity decay per cycle. Default 0.94.
    pub decay: f64,
    /// Movement noise factor (noise radius ≤ rand·|v|). Default 0.05.
    pub rand: f64,
    /// Weight for wind only. Default 0.2.
    pub weight: f64,
    /// Speed cap, m/cycle. Default 3.0.
    pub speed_max: f64,
    /// Acceleration cap, m/cycle². Default 2.7.
    pub accel_max: f64,
}

impl Default for BallParams {
    fn default() -> Self {
        BallParams {
            size: 0.085,
            decay: 0.94,
            rand: 0.05,
            weight: 0.2,
            speed_max: 3.0,
            accel_max: 2.7,
        }
    }
}

/// A (heterogeneous) player type, as in the rcg's `player_type` line. Type 0 copies the server defaults
/// (`heteroplayer.cpp:220-244`); HFO only ever uses type 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlayerType {
    /// Speed cap, m/cycle. Default 1.05.
    pub player_speed_max: f64,
    /// Stamina regained per cycle at recovery 1. Default 45.
    pub stamina_inc_max: f64,
    /// Velocity decay per cycle. Default 0.4.
    pub player_decay: f64,
    /// Turn inertia: actual turn = moment / (1 + inertia·|v|). Default 5.0.
    pub inertia_moment: f64,
    /// Dash power to acceleration, m/cycle² per power unit. Default 0.006.
    pub dash_power_rate: f64,
    /// Radius, m. Default 0.3.
    pub player_size: f64,
    /// Kickable margin beyond the two radii, m. Default 0.7.
    pub kickable_margin: f64,
    /// Kick noise factor. Default 0.1 (zero with `deterministic`).
    pub kick_rand: f64,
    /// Stamina that may be spent below zero in one dash. Default 50.
    pub extra_stamina: f64,
    /// Maximum (and initial) effort. Default 1.0.
    pub effort_max: f64,
    /// Minimum effort. Default 0.6.
    pub effort_min: f64,
    /// Kick power to acceleration. Default 0.027.
    pub kick_power_rate: f64,
    /// Foul detection probability (foul tackles are off in HFO). Default 0.5.
    pub foul_detect_probability: f64,
    /// Goalie catchable-area length stretch. Default 1.0.
    pub catchable_area_l_stretch: f64,
}

impl Default for PlayerType {
    fn default() -> Self {
        PlayerType {
            player_speed_max: 1.05,
            stamina_inc_max: 45.0,
            player_decay: 0.4,
            inertia_moment: 5.0,
            dash_power_rate: 0.006,
            player_size: 0.3,
            kickable_margin: 0.7,
            kick_rand: 0.1,
            extra_stamina: 50.0,
            effort_max: 1.0,
            effort_min: 0.6,
            kick_power_rate: 0.027,
            foul_detect_probability: 0.5,
            catchable_area_l_stretch: 1.0,
        }
    }
}

/// Player parameters shared by all types (`serverparam.cpp:139-148`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlayerParams {
    /// Movement and turn noise factor. Default 0.1 (zero with `deterministic`).
    pub player_rand: f64,
    /// Weight for wind only. Default 60.
    pub player_weight: f64,
    /// Acceleration cap, m/cycle². Default 1.0.
    pub player_accel_max: f64,
}

impl Default for PlayerParams {
    fn default() -> Self {
        PlayerParams {
            player_rand: 0.1,
            player_weight: 60.0,
            player_accel_max: 1.0,
        }
    }
}

/// Dash and turn command ranges (`serverparam.cpp:190-191, 342-348`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DashParams {
    /// Minimum dash power. Default −100.
    pub min_dash_power: f64,
    /// Maximum dash power. Default 100.
    pub max_dash_power: f64,
    /// Minimum dash direction, degrees. Default −180.
    pub min_dash_angle: f64,
    /// Maximum dash direction, degrees. Default 180.
    pub max_dash_angle: f64,
    /// Dash directions are rounded to multiples of this, degrees (15.2.2: 45; 15.6+: 1). 0 disables.
    pub dash_angle_step: f64,
    /// Efficiency of a dash at ±90°. Default 0.4.
    pub side_dash_rate: f64,
    /// Efficiency of a dash at 180°. Default 0.6.
    pub back_dash_rate: f64,
    /// Minimum turn moment, degrees. Default −180.
    pub min_moment: f64,
    /// Maximum turn moment, degrees. Default 180.
    pub max_moment: f64,
}

impl Default for DashParams {
    fn default() -> Self {
        DashParams {
            min_dash_power: -100.0,
            max_dash_power: 100.0,
            min_dash_angle: -180.0,
            max_dash_angle: 180.0,
            dash_angle_step: 45.0,
            side_dash_rate: 0.4,
            back_dash_rate: 0.6,
            min_moment: -180.0,
            max_moment: 180.0,
        }
    }
}

/// Kick ranges (`serverparam.cpp:180-181`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KickParams {
    /// Minimum kick power. Default −100 (the server accepts negative kicks).
    pub min_power: f64,
    /// Maximum kick power. Default 100.
    pub max_power: f64,
}

impl Default for KickParams {
    fn default() -> Self {
        KickParams {
            min_power: -100.0,
            max_power: 100.0,
        }
    }
}

/// Tackle model, v12+ (`serverparam.cpp:276-354`). Foul tackles are not modelled (HFO never sends them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TackleParams {
    /// Reach in front of the body, m. Default 2.0.
    pub tackle_dist: f64,
    /// Reach behind the body, m. Default 0.0.
    pub tackle_back_dist: f64,
    /// Half-width of the tackle area, m. Default 1.25.
    pub tackle_width: f64,
    /// Exponent of the failure probability. Default 6.
    pub tackle_exponent: f64,
    /// Cycles a tackler is frozen. Default 10.
    pub tackle_cycles: u32,
    /// Power to acceleration. Default 0.027.
    pub tackle_power_rate: f64,
    /// Power of a forward tackle. Default 100.
    pub max_tackle_power: f64,
    /// Power of a backward tackle. Default 0.
    pub max_back_tackle_power: f64,
    /// Tackle noise multiplier over kick_rand. Default 2.0.
    pub tackle_rand_factor: f64,
}

impl Default for TackleParams {
    fn default() -> Self {
        TackleParams {
            tackle_dist: 2.0,
            tackle_back_dist: 0.0,
            tackle_width: 1.25,
            tackle_exponent: 6.0,
            tackle_cycles: 10,
            tackle_power_rate: 0.027,
            max_tackle_power: 100.0,
            max_back_tackle_power: 0.0,
            tackle_rand_factor: 2.0,
        }
    }
}

/// Goalie catch (`serverparam.cpp:168-172`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CatchParams {
    /// Length of the catchable rectangle along the catch direction, m. Default 1.2.
    pub catchable_area_l: f64,
    /// Width of the catchable rectangle, m. Default 1.0.
    pub catchable_area_w: f64,
    /// Success probability inside the rectangle. Default 1.0.
    pub catch_probability: f64,
    /// Cycles between two catch attempts. Default 5.
    pub catch_ban_cycle: u32,
}

impl Default for CatchParams {
    fn default() -> Self {
        CatchParams {
            catchable_area_l: 1.2,
            catchable_area_w: 1.0,
            catch_probability: 1.0,
            catch_ban_cycle: 5,
        }
    }
}

/// Stamina, effort and recovery, v13+ capacity model (`serverparam.cpp:150-159, 334, 341`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StaminaParams {
    /// Maximum stamina. Default 8000.
    pub stamina_max: f64,
    /// Initial stamina capacity; negative disables the capacity model. Default 130600.
    pub stamina_capacity: f64,
    /// Recovery decreases below this fraction of stamina_max. Default 0.3.
    pub recover_dec_thr: f64,
    /// Recovery decrement per cycle. Default 0.002.
    pub recover_dec: f64,
    /// Minimum recovery. Default 0.5.
    pub recover_min: f64,
    /// Initial recovery. Default 1.0.
    pub recover_init: f64,
    /// Effort decreases below this fraction of stamina_max. Default 0.3.
    pub effort_dec_thr: f64,
    /// Effort decrement per cycle. Default 0.005.
    pub effort_dec: f64,
    /// Effort increases above this fraction of stamina_max. Default 0.6.
    pub effort_inc_thr: f64,
    /// Effort increment per cycle. Default 0.01.
    pub effort_inc: f64,
    /// Initial effort. Default 1.0.
    pub effort_init: f64,
}

impl Default for StaminaParams {
    fn default() -> Self {
        StaminaParams {
            stamina_max: 8000.0,
            stamina_capacity: 130_600.0,
            recover_dec_thr: 0.3,
            recover_dec: 0.002,
            recover_min: 0.5,
            recover_init: 1.0,
            effort_dec_thr: 0.3,
            effort_dec: 0.005,
            effort_inc_thr: 0.6,
            effort_inc: 0.01,
            effort_init: 1.0,
        }
    }
}

/// Wind (`serverparam.cpp:202-205`). Off by default, as in HFO.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindParams {
    /// Wind force. Default 0.
    pub wind_force: f64,
    /// Wind direction, degrees. Default 0.
    pub wind_dir: f64,
    /// Wind randomness; wind acts only when this is ≥ 1e−10. Default 0.
    pub wind_rand: f64,
    /// Wind weight divisor. Default 10000.
    pub wind_weight: f64,
}

impl Default for WindParams {
    fn default() -> Self {
        WindParams {
            wind_force: 0.0,
            wind_dir: 0.0,
            wind_rand: 0.0,
            wind_weight: 10_000.0,
        }
    }
}

/// The HFO referee (`HFORef`) and trial placement, as the `bin/HFO` launcher sets them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HfoParams {
    /// Cycles per trial before OUT_OF_TIME (`--frames-per-trial`); ≤ 0 disables. Default 1000.
    pub max_trial_time: i64,
    /// Cycles without a touch before OUT_OF_TIME (`--untouched-time`); ≤ 0 disables. Default 100.
    pub max_untouched_time: i64,
    /// Trials before the server finishes (`--trials`); ≤ 0 is unlimited. Default −1.
    pub max_trials: i64,
    /// Cycles before the server finishes (`--frames`); ≤ 0 is unlimited. Default −1.
    pub max_frames: i64,
    /// Offense player (1-based, in unum order) placed on the ball; 0 = none. Default 0.
    pub offense_on_ball: u32,
    /// Ball x range at reset, fractions of the half-length 52.5 m, clamped to [0, 1]. Default 0.0.
    pub ball_x_min: f64,
    /// See `ball_x_min`. Default 0.2.
    pub ball_x_max: f64,
    /// Ball y range at reset, fractions of the half-width 34 m, clamped to [−1, 1]. Default −0.8.
    pub ball_y_min: f64,
    /// See `ball_y_min`. Default 0.8.
    pub ball_y_max: f64,
}

impl Default for HfoParams {
    fn default() -> Self {
        HfoParams {
            max_trial_time: 1000,
            max_untouched_time: 100,
            max_trials: -1,
            max_frames: -1,
            offense_on_ball: 0,
            ball_x_min: 0.0,
            ball_x_max: 0.2,
            ball_y_min: -0.8,
            ball_y_max: 0.8,
        }
    }
}

/// Which collision-world implementation answers the overlap queries. Both give identical results;
/// they differ only in speed (see `benches/sim_step.rs` and the README).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum CollisionBackend {
    /// parry2d pairwise ball–ball intersection tests over all pairs (fastest for 2–23 bodies).
    #[default]
    Pairwise,
    /// rapier2d's collision pipeline (broad phase + narrow phase) over kinematic colliders.
    RapierPipeline,
}

/// Collision handling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CollisionParams {
    /// Implementation of the overlap queries.
    pub backend: CollisionBackend,
    /// Overlap-resolution passes per step (rcssserver: 10).
    pub max_passes: u32,
}

impl Default for CollisionParams {
    fn default() -> Self {
        CollisionParams {
            backend: CollisionBackend::Pairwise,
            max_passes: 10,
        }
    }
}

/// All simulation parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Zero every noise source like HFO's `--deterministic` (player_rand, ball_rand, kick_rand,
    /// wind_rand = 0). Tackle success stays random, as in the server.
    pub deterministic: bool,
    /// Ball parameters.
    pub ball: BallParams,
    /// Parameters shared by all players.
    pub player: PlayerParams,
    /// Player types; index 0 is the default type every HFO player uses.
    pub player_types: Vec<PlayerType>,
    /// Dash and turn.
    pub dash: DashParams,
    /// Kick.
    pub kick: KickParams,
    /// Tackle.
    pub tackle: TackleParams,
    /// Goalie catch.
    pub catch: CatchParams,
    /// Stamina.
    pub stamina: StaminaParams,
    /// Wind.
    pub wind: WindParams,
    /// HFO referee and trial placement.
    pub hfo: HfoParams,
    /// Collision handling.
    pub collision: CollisionParams,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            deterministic: false,
            ball: BallParams::default(),
            player: PlayerParams::default(),
            player_types: vec![PlayerType::default()],
            dash: DashParams::default(),
            kick: KickParams::default(),
            tackle: TackleParams::default(),
            catch: CatchParams::default(),
            stamina: StaminaParams::default(),
            wind: WindParams::default(),
            hfo: HfoParams::default(),
            collision: CollisionParams::default(),
        }
    }
}

impl SimConfig {
    /// The defaults with every noise source off (HFO `--deterministic`).
    pub fn deterministic() -> SimConfig {
        SimConfig {
            deterministic: true,
            ..SimConfig::default()
        }
    }

    /// Parses a TOML document (only the fields it names change) and validates it.
    pub fn from_toml_str(text: &str) -> Result<SimConfig, SimError> {
        let cfg: SimConfig =
            toml::from_str(text).map_err(|e| SimError::InvalidConfig(e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// `rand`, or 0 when the config is deterministic (every noise source off).
    #[inline]
    fn unless_deterministic(&self, rand: f64) -> f64 {
        if self.deterministic { 0.0 } else { rand }
    }

    /// Effective player movement/turn noise.
    #[inline]
    pub fn player_rand(&self) -> f64 {
        self.unless_deterministic(self.player.player_rand)
    }

    /// Effective ball movement noise.
    #[inline]
    pub fn ball_rand(&self) -> f64 {
        self.unless_deterministic(self.ball.rand)
    }

    /// Effective kick noise of a player type.
    #[inline]
    pub fn kick_rand(&self, ty: &PlayerType) -> f64 {
        self.unless_deterministic(ty.kick_rand)
    }

    /// Effective wind randomness.
    #[inline]
    pub fn wind_rand(&self) -> f64 {
        self.unless_deterministic(self.wind.wind_rand)
    }

    /// Kickable area (centre-to-centre) of a player type: player_size + ball_size + kickable_margin.
    #[inline]
    pub fn kickable_area(&self, ty: &PlayerType) -> f64 {
        ty.player_size + self.ball.size + ty.kickable_margin
    }

    /// Checks ranges that would make the model meaningless (negative sizes, decays outside [0, 1], …).
    pub fn validate(&self) -> Result<(), SimError> {
        let bad =
            |what: &str, v: f64| SimError::InvalidConfig(format!("{what} = {v} is out of range"));
        // Every real parameter must be finite: a NaN or infinity would either make `f64::clamp`
        // panic in the step (command ranges) or turn the state into NaN a few cycles later.
        let (b, pl, d, k, t, c, s, w) = (
            &self.ball,
            &self.player,
            &self.dash,
            &self.kick,
            &self.tackle,
            &self.catch,
            &self.stamina,
            &self.wind,
        );
        let scalars = [
            ("ball.size", b.size),
            ("ball.decay", b.decay),
            ("ball.rand", b.rand),
            ("ball.weight", b.weight),
            ("ball.speed_max", b.speed_max),
            ("ball.accel_max", b.accel_max),
            ("player.player_rand", pl.player_rand),
            ("player.player_weight", pl.player_weight),
            ("player.player_accel_max", pl.player_accel_max),
            ("dash.min_dash_power", d.min_dash_power),
            ("dash.max_dash_power", d.max_dash_power),
            ("dash.min_dash_angle", d.min_dash_angle),
            ("dash.max_dash_angle", d.max_dash_angle),
            ("dash.dash_angle_step", d.dash_angle_step),
            ("dash.side_dash_rate", d.side_dash_rate),
            ("dash.back_dash_rate", d.back_dash_rate),
            ("dash.min_moment", d.min_moment),
            ("dash.max_moment", d.max_moment),
            ("kick.min_power", k.min_power),
            ("kick.max_power", k.max_power),
            ("tackle.tackle_dist", t.tackle_dist),
            ("tackle.tackle_back_dist", t.tackle_back_dist),
            ("tackle.tackle_width", t.tackle_width),
            ("tackle.tackle_exponent", t.tackle_exponent),
            ("tackle.tackle_power_rate", t.tackle_power_rate),
            ("tackle.max_tackle_power", t.max_tackle_power),
            ("tackle.max_back_tackle_power", t.max_back_tackle_power),
            ("tackle.tackle_rand_factor", t.tackle_rand_factor),
            ("catch.catchable_area_l", c.catchable_area_l),
            ("catch.catchable_area_w", c.catchable_area_w),
            ("catch.catch_probability", c.catch_probability),
            ("stamina.stamina_max", s.stamina_max),
            ("stamina.stamina_capacity", s.stamina_capacity),
            ("stamina.recover_dec_thr", s.recover_dec_thr),
            ("stamina.recover_dec", s.recover_dec),
            ("stamina.recover_min", s.recover_min),
            ("stamina.recover_init", s.recover_init),
            ("stamina.effort_dec_thr", s.effort_dec_thr),
            ("stamina.effort_dec", s.effort_dec),
            ("stamina.effort_inc_thr", s.effort_inc_thr),
            ("stamina.effort_inc", s.effort_inc),
            ("stamina.effort_init", s.effort_init),
            ("wind.wind_force", w.wind_force),
            ("wind.wind_dir", w.wind_dir),
            ("wind.wind_rand", w.wind_rand),
            ("wind.wind_weight", w.wind_weight),
            ("hfo.ball_x_min", self.hfo.ball_x_min),
            ("hfo.ball_x_max", self.hfo.ball_x_max),
            ("hfo.ball_y_min", self.hfo.ball_y_min),
            ("hfo.ball_y_max", self.hfo.ball_y_max),
        ];
        if let Some((name, v)) = scalars.iter().find(|(_, v)| !v.is_finite()) {
            return Err(bad(name, *v));
        }
        for (i, ty) in self.player_types.iter().enumerate() {
            let fields = [
                ("player_speed_max", ty.player_speed_max),
                ("stamina_inc_max", ty.stamina_inc_max),
                ("player_decay", ty.player_decay),
                ("inertia_moment", ty.inertia_moment),
                ("dash_power_rate", ty.dash_power_rate),
                ("player_size", ty.player_size),
                ("kickable_margin", ty.kickable_margin),
                ("kick_rand", ty.kick_rand),
                ("extra_stamina", ty.extra_stamina),
                ("effort_max", ty.effort_max),
                ("effort_min", ty.effort_min),
                ("kick_power_rate", ty.kick_power_rate),
                ("foul_detect_probability", ty.foul_detect_probability),
                ("catchable_area_l_stretch", ty.catchable_area_l_stretch),
            ];
            if let Some((name, v)) = fields.iter().find(|(_, v)| !v.is_finite()) {
                return Err(bad(&format!("player_types[{i}].{name}"), *v));
            }
        }
        // `f64::clamp(min, max)` panics when min > max: every command range must be ordered.
        for (name, lo, hi) in [
            ("dash power", d.min_dash_power, d.max_dash_power),
            ("dash angle", d.min_dash_angle, d.max_dash_angle),
            ("moment", d.min_moment, d.max_moment),
            ("kick power", k.min_power, k.max_power),
        ] {
            if lo > hi {
                return Err(SimError::InvalidConfig(format!(
                    "{name} range [{lo}, {hi}] is empty"
                )));
            }
        }
        if self.ball.size <= 0.0 {
            return Err(bad("ball.size", self.ball.size));
        }
        if !(0.0..=1.0).contains(&self.ball.decay) {
            return Err(bad("ball.decay", self.ball.decay));
        }
        if self.ball.rand < 0.0 || self.player.player_rand < 0.0 {
            return Err(bad(
                "noise (rand)",
                self.ball.rand.min(self.player.player_rand),
            ));
        }
        if self.player_types.is_empty() {
            return Err(SimError::InvalidConfig(
                "player_types must hold at least type 0".into(),
            ));
        }
        for (i, t) in self.player_types.iter().enumerate() {
            if t.player_size <= 0.0 {
                return Err(bad(
                    &format!("player_types[{i}].player_size"),
                    t.player_size,
                ));
            }
            if !(0.0..=1.0).contains(&t.player_decay) {
                return Err(bad(
                    &format!("player_types[{i}].player_decay"),
                    t.player_decay,
                ));
            }
            // (every value is known to be finite here, so plain comparisons suffice)
            if t.player_speed_max <= 0.0 || t.inertia_moment < 0.0 || t.kickable_margin < 0.0 {
                return Err(SimError::InvalidConfig(format!(
                    "player_types[{i}] has a negative or NaN size/speed/inertia"
                )));
            }
            if !(t.effort_min > 0.0 && t.effort_min <= t.effort_max) {
                return Err(SimError::InvalidConfig(format!(
                    "player_types[{i}]: need 0 < effort_min <= effort_max"
                )));
            }
        }
        if self.stamina.stamina_max <= 0.0 {
            return Err(bad("stamina.stamina_max", self.stamina.stamina_max));
        }
        if self.collision.max_passes == 0 {
            return Err(SimError::InvalidConfig(
                "collision.max_passes must be at least 1".into(),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_overrides_only_named_fields() {
        let cfg = SimConfig::from_toml_str("deterministic = true\n[ball]\ndecay = 0.9\n").unwrap();
        assert!(cfg.deterministic);
        assert_eq!(cfg.ball.decay, 0.9);
        assert_eq!(cfg.ball.size, 0.085);
        assert_eq!(cfg.player_types.len(), 1);
    }

    #[test]
    fn invalid_toml_is_a_typed_error() {
        assert!(matches!(
            SimConfig::from_toml_str("[ball]\ndecay = 2.0\n"),
            Err(SimError::InvalidConfig(_))
        ));
        assert!(matches!(
            SimConfig::from_toml_str("[ball]\nsize = \"big\"\n"),
            Err(SimError::InvalidConfig(_))
        ));
        assert!(matches!(
            SimConfig::from_toml_str("no_such_field = 1\n"),
            Err(SimError::InvalidConfig(_))
        ));
    }

    #[test]
    fn default_roundtrips_through_toml() {
        let text = toml::to_string(&SimConfig::default()).unwrap();
        assert_eq!(
            SimConfig::from_toml_str(&text).unwrap(),
            SimConfig::default()
        );
    }
}
