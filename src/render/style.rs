//! Colours, sizes and the view of a rendered frame.
//!
//! # How it works
//! 1. [`Style`] is plain data: the caller picks the resolution, the view ([`View::HalfField`] for HFO,
//!    [`View::FullField`]) and the palette; [`Style::default`] is a 640×416 HFO half-field view.
//! 2. Colours are sRGB bytes ([`Rgba`]); the renderer writes them unchanged into an `Rgba8Unorm`
//!    target, so a solid fill reads back as exactly the colour given here (pixel tests rely on it).
//! 3. Sizes of players and the ball are drawn enlarged (as rcssmonitor's "enlarge" mode does):
//!    the true 0.3 m / 0.085 m would be 3 px / 1 px at 640 px. The kickable ring is drawn at its true
//!    radius (player size + kickable margin + ball size = 1.085 m), because that is what it means.

use serde::{Deserialize, Serialize};

/// An sRGB colour with straight alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Rgba(pub [u8; 4]);

impl Rgba {
    /// An opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Rgba {
        Rgba([r, g, b, 255])
    }
    /// The same colour with another alpha.
    pub const fn with_alpha(self, a: u8) -> Rgba {
        Rgba([self.0[0], self.0[1], self.0[2], a])
    }
    /// Components as floats in [0, 1].
    pub fn to_f32(self) -> [f32; 4] {
        self.0.map(|c| c as f32 / 255.0)
    }
}

/// Which part of the pitch the frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum View {
    /// HFO's half: 0 ≤ x ≤ 52.5, |y| ≤ 34, plus a margin and the goal.
    #[default]
    HalfField,
    /// The whole pitch, both goals.
    FullField,
}

/// Everything that decides how a state looks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Style {
    /// Frame width, px.
    pub width: u32,
    /// Frame height, px.
    pub height: u32,
    /// Visible region; the field is centred and letterboxed to the frame's aspect.
    pub view: View,
    /// Margin around the view's field region, m.
    pub margin: f64,
    /// Background (outside the pitch and inside it: grass).
    pub grass: Rgba,
    /// Field lines.
    pub lines: Rgba,
    /// Field line width, px.
    pub line_px: f32,
    /// Goal mouth fill (behind the goal line).
    pub goal: Rgba,
    /// Goal posts.
    pub posts: Rgba,
    /// Drawn post radius, m (the true 0.06 m is sub-pixel).
    pub post_radius: f64,
    /// Offense (left team) fill.
    pub offense: Rgba,
    /// Defense (right team) fill.
    pub defense: Rgba,
    /// Goalie fill (either team).
    pub goalie: Rgba,
    /// Player outline and body-direction tick.
    pub player_outline: Rgba,
    /// Drawn player radius, m.
    pub player_radius: f64,
    /// Kickable-area ring radius, m (`None` hides the ring).
    pub kickable_radius: Option<f64>,
    /// Kickable ring colour.
    pub kickable: Rgba,
    /// Ball fill.
    pub ball: Rgba,
    /// Ball outline.
    pub ball_outline: Rgba,
    /// Drawn ball radius, m.
    pub ball_radius: f64,
    /// Trail colour (ball and players), used by [`crate::render::scene_with_trails`].
    pub trail: Rgba,
    /// Trail length in cycles (0 = none).
    pub trail_len: usize,
    /// Draw the cycle / trial label in the top-left corner.
    pub labels: bool,
    /// Label colour.
    pub text: Rgba,
    /// Label glyph scale (1 = 5×7 px glyphs).
    pub text_scale: f32,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            width: 640,
            height: 416,
            view: View::HalfField,
            margin: 3.0,
            grass: Rgba::rgb(31, 160, 31),
            lines: Rgba::rgb(255, 255, 255),
            line_px: 1.5,
            goal: Rgba::rgb(40, 40, 40),
            posts: Rgba::rgb(230, 30, 30),
            post_radius: 0.35,
            offense: Rgba::rgb(255, 215, 0),
            defense: Rgba::rgb(0, 120, 255),
            goalie: Rgba::rgb(230, 60, 200),
            player_outline: Rgba::rgb(0, 0, 0),
            player_radius: 0.9,
            kickable_radius: Some(1.085),
            kickable: Rgba::rgb(255, 255, 255).with_alpha(140),
            ball: Rgba::rgb(255, 255, 255),
            ball_outline: Rgba::rgb(0, 0, 0),
            ball_radius: 0.6,
            trail: Rgba::rgb(255, 255, 255).with_alpha(110),
            trail_len: 0,
            labels: true,
            text: Rgba::rgb(255, 255, 255),
            text_scale: 2.0,
        }
    }
}

impl Style {
    /// The default style at another size.
    pub fn sized(width: u32, height: u32) -> Style {
        Style {
            width,
            height,
            ..Style::default()
        }
    }
}
