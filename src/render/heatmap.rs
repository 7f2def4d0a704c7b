//! Position-distribution heatmaps over the HFO half field (seed 004's figures: goal on the right).
//!
//! # How it works
//! 1. [`Heatmap`] is a CPU grid of counts over 0 ≤ x ≤ 52.5, |y| ≤ 34 at a chosen bin size;
//!    [`Heatmap::add`] bins one entity of one state (points outside the half are clamped into the
//!    edge bins, so every sample counts once).
//! 2. [`Heatmap::distribution`] normalises the counts to sum to 1 (a position distribution).
//! 3. [`Heatmap::to_scene`] lays out a figure — cells coloured with viridis (perceptually uniform,
//!    readable in grey scale), field lines and goal drawn over them, a colour bar, title and axis
//!    labels in the built-in font — that the GPU renderer draws like any frame.
//! 4. [`Heatmap::write_csv`] writes the bins (edges, count, probability) beside the PNG.

use std::fmt::Write as _;
use std::path::Path;

use crate::render::font;
use crate::render::gpu::RenderError;
use crate::render::scene::{Scene, Shape, push_field};
use crate::render::style::{Rgba, Style, View};
use crate::sim::field::{HALF_LENGTH, HALF_WIDTH};
use crate::sim::state::{MatchState, PlayerId, Side, Vec2};

/// What a heatmap counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entity {
    /// The ball.
    Ball,
    /// One player (e.g. the learning agent).
    Player(PlayerId),
    /// Every offense (left-team) player.
    Offense,
    /// Every defense (right-team) player that is not the goalie.
    Defense,
    /// The goalie(s).
    Goalie,
}

/// A 2D histogram of positions over the HFO half.
#[derive(Clone, Debug, PartialEq)]
pub struct Heatmap {
    /// Bin size, m.
    pub bin: f64,
    /// Bins along x.
    pub nx: usize,
    /// Bins along y.
    pub ny: usize,
    /// Counts, row-major: `counts[iy * nx + ix]`, iy = 0 at y = −34.
    pub counts: Vec<u64>,
    /// Total samples.
    pub samples: u64,
}

/// matplotlib's viridis at nine evenly spaced points; [`viridis`] interpolates between them.
const VIRIDIS: [[u8; 3]; 9] = [
    [0x44, 0x01, 0x54],
    [0x47, 0x2d, 0x7b],
    [0x3b, 0x52, 0x8b],
    [0x2c, 0x72, 0x8e],
    [0x21, 0x91, 0x8c],
    [0x28, 0xae, 0x80],
    [0x5e, 0xc9, 0x62],
    [0xad, 0xdc, 0x30],
    [0xfd, 0xe7, 0x25],
];

/// The viridis colour of `t` ∈ [0, 1] (clamped).
pub fn viridis(t: f64) -> Rgba {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = t * (VIRIDIS.len() - 1) as f64;
    let i = (f.floor() as usize).min(VIRIDIS.len() - 2);
    let u = f - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |k: usize| (a[k] as f64 + (b[k] as f64 - a[k] as f64) * u).round() as u8;
    Rgba::rgb(mix(0), mix(1), mix(2))
}

impl Heatmap {
    /// An empty grid over the half field with square bins of `bin` metres (clamped to ≥ 0.1 m).
    pub fn new(bin: f64) -> Heatmap {
        let bin = if bin.is_finite() { bin.max(0.1) } else { 1.0 };
        let nx = (HALF_LENGTH / bin).ceil() as usize;
        let ny = (2.0 * HALF_WIDTH / bin).ceil() as usize;
        Heatmap {
            bin,
            nx,
            ny,
            counts: vec![0; nx * ny],
            samples: 0,
        }
    }

    /// Bin indices of a point (clamped into the grid).
    pub fn bin_of(&self, p: Vec2) -> (usize, usize) {
        let ix = ((p.x / self.bin).floor().max(0.0) as usize).min(self.nx - 1);
        let iy = (((p.y + HALF_WIDTH) / self.bin).floor().max(0.0) as usize).min(self.ny - 1);
        (ix, iy)
    }

    /// Counts one point.
    pub fn add_point(&mut self, p: Vec2) {
        if !p.is_finite() {
            return;
        }
        let (ix, iy) = self.bin_of(p);
        self.counts[iy * self.nx + ix] += 1;
        self.samples += 1;
    }

    /// Counts the entity's position(s) in one state.
    pub fn add(&mut self, state: &MatchState, entity: Entity) {
        match entity {
            Entity::Ball => self.add_point(state.ball.pos),
            Entity::Player(id) => {
                if let Some(p) = state.player(id) {
                    self.add_point(p.pos);
                }
            }
            Entity::Offense | Entity::Defense | Entity::Goalie => {
                for p in &state.players {
                    let hit = match entity {
                        Entity::Offense => p.id.side == Side::Left,
                        Entity::Defense => p.id.side == Side::Right && !p.goalie,
                        _ => p.goalie,
                    };
                    if hit {
                        self.add_point(p.pos);
                    }
                }
            }
        }
    }

    /// Adds another grid of the same shape (e.g. from another recording).
    pub fn merge(&mut self, other: &Heatmap) {
        if other.nx == self.nx && other.ny == self.ny {
            for (a, b) in self.counts.iter_mut().zip(&other.counts) {
                *a += b;
            }
            self.samples += other.samples;
        }
    }

    /// Probabilities summing to 1 (all zeros when there are no samples).
    pub fn distribution(&self) -> Vec<f64> {
        let n = self.samples.max(1) as f64;
        self.counts.iter().map(|&c| c as f64 / n).collect()
    }

    /// Centre (m) of bin (ix, iy).
    pub fn bin_center(&self, ix: usize, iy: usize) -> Vec2 {
        Vec2::new(
            (ix as f64 + 0.5) * self.bin,
            (iy as f64 + 0.5) * self.bin - HALF_WIDTH,
        )
    }

    /// Probability mass within `radius` metres of `p` (bin centres inside the disc).
    pub fn mass_near(&self, p: Vec2, radius: f64) -> f64 {
        let d = self.distribution();
        let mut m = 0.0;
        for iy in 0..self.ny {
            for ix in 0..self.nx {
                if self.bin_center(ix, iy).distance(p) <= radius {
                    m += d[iy * self.nx + ix];
                }
            }
        }
        m
    }

    /// The bins as CSV: `x_min,x_max,y_min,y_max,count,probability`.
    pub fn to_csv(&self) -> String {
        let d = self.distribution();
        let mut s = String::from("x_min,x_max,y_min,y_max,count,probability\n");
        for iy in 0..self.ny {
            for ix in 0..self.nx {
                let k = iy * self.nx + ix;
                let (x0, y0) = (ix as f64 * self.bin, iy as f64 * self.bin - HALF_WIDTH);
                let _ = writeln!(
                    s,
                    "{x0},{},{y0},{},{},{}",
                    (x0 + self.bin).min(HALF_LENGTH),
                    (y0 + self.bin).min(HALF_WIDTH),
                    self.counts[k],
                    d[k]
                );
            }
        }
        s
    }

    /// Writes [`Heatmap::to_csv`] to `path` (atomically).
    pub fn write_csv(&self, path: &Path) -> Result<(), RenderError> {
        Ok(crate::fsio::write_atomic(path, self.to_csv().as_bytes())?)
    }

    /// The figure: heatmap, field lines, colour bar, title and axis labels.
    pub fn to_scene(&self, title: &str, width: u32, height: u32) -> Scene {
        let (w, h) = (width.max(64) as f64, height.max(64) as f64);
        let ink = Rgba::rgb(20, 20, 20);
        let ts: f32 = if w >= 600.0 { 2.0 } else { 1.0 };
        let tsd = ts as f64;
        // Plot rectangle (px): room for the title, the tick labels and the colour bar.
        let (left, right, top, bottom) = (
            16.0 + 30.0 * tsd,
            60.0 + 40.0 * tsd,
            20.0 + 22.0 * tsd,
            18.0 + 22.0 * tsd,
        );
        let (pw, ph) = ((w - left - right).max(10.0), (h - top - bottom).max(10.0));
        let fw = HALF_LENGTH + 2.44; // field plus the goal depth, so the goal shows on the right
        let fh = 2.0 * HALF_WIDTH;
        let scale = (pw / fw).min(ph / fh);
        let px0 = left + (pw - fw * scale) / 2.0;
        let py0 = top + (ph - fh * scale) / 2.0;
        let mut sc = Scene {
            width,
            height,
            background: Rgba::rgb(255, 255, 255),
            origin: Vec2::new(-px0 / scale, -HALF_WIDTH - py0 / scale),
            scale,
            shapes: Vec::new(),
        };
        let d = self.distribution();
        let pmax = d.iter().cloned().fold(0.0, f64::max);
        for iy in 0..self.ny {
            for ix in 0..self.nx {
                let k = iy * self.nx + ix;
                let x0 = ix as f64 * self.bin;
                let y0 = iy as f64 * self.bin - HALF_WIDTH;
                sc.shapes.push(Shape::Rect {
                    min: Vec2::new(x0, y0),
                    max: Vec2::new(
                        (x0 + self.bin).min(HALF_LENGTH),
                        (y0 + self.bin).min(HALF_WIDTH),
                    ),
                    color: viridis(if pmax > 0.0 { d[k] / pmax } else { 0.0 }),
                });
            }
        }
        let style = Style {
            view: View::HalfField,
            lines: Rgba::rgb(255, 255, 255).with_alpha(200),
            goal: Rgba::rgb(90, 90, 90),
            line_px: 1.5,
            post_radius: 0.4,
            ..Style::default()
        };
        push_field(&mut sc.shapes, &style);
        // Axis ticks and labels.
        let (o, k) = (sc.origin, sc.scale);
        let field_px = move |p: Vec2| [((p.x - o.x) * k) as f32, ((p.y - o.y) * k) as f32];
        let mut texts = Vec::new();
        for x in (0..=50).step_by(10) {
            let p = field_px(Vec2::new(x as f64, HALF_WIDTH));
            let s = x.to_string();
            texts.push(([p[0] - font::text_width(&s, ts) / 2.0, p[1] + 4.0 * ts], s));
            sc.shapes.push(Shape::PixelRect {
                min: [p[0] - 0.5, p[1]],
                max: [p[0] + 0.5, p[1] + 3.0 * ts],
                color: ink,
            });
        }
        for y in (-30..=30).step_by(10) {
            let p = field_px(Vec2::new(0.0, y as f64));
            let s = y.to_string();
            texts.push((
                [p[0] - 5.0 * ts - font::text_width(&s, ts), p[1] - 3.5 * ts],
                s,
            ));
            sc.shapes.push(Shape::PixelRect {
                min: [p[0] - 3.0 * ts, p[1] - 0.5],
                max: [p[0], p[1] + 0.5],
                color: ink,
            });
        }
        let bl = field_px(Vec2::new(HALF_LENGTH / 2.0, HALF_WIDTH));
        let xl = "X (M)  GOAL ON THE RIGHT";
        texts.push((
            [bl[0] - font::text_width(xl, ts) / 2.0, bl[1] + 14.0 * ts],
            xl.into(),
        ));
        let tl = field_px(Vec2::new(0.0, -HALF_WIDTH));
        texts.push((
            [(tl[0] - 28.0 * ts).max(2.0), tl[1] - 10.0 * ts],
            "Y (M)".into(),
        ));
        texts.push((
            [(w as f32 - font::text_width(title, ts)) / 2.0, 4.0 * ts],
            title.to_string(),
        ));
        // Colour bar.
        let br = field_px(Vec2::new(HALF_LENGTH + 2.44, HALF_WIDTH));
        let tr = field_px(Vec2::new(HALF_LENGTH + 2.44, -HALF_WIDTH));
        let (cx0, cx1) = (br[0] + 10.0 * ts, br[0] + 10.0 * ts + 12.0 * ts);
        let steps = 64;
        for i in 0..steps {
            let t0 = i as f32 / steps as f32;
            let t1 = (i + 1) as f32 / steps as f32;
            let y_top = br[1] - (br[1] - tr[1]) * t1;
            let y_bot = br[1] - (br[1] - tr[1]) * t0;
            sc.shapes.push(Shape::PixelRect {
                min: [cx0, y_top],
                max: [cx1, y_bot + 0.5],
                color: viridis((i as f64 + 0.5) / steps as f64),
            });
        }
        for (t, v) in [(0.0, 0.0), (0.5, pmax / 2.0), (1.0, pmax)] {
            let y = br[1] - (br[1] - tr[1]) * t as f32;
            let s = format!("{v:.4}");
            texts.push(([cx1 + 3.0 * ts, y - 3.5 * ts], s));
        }
        texts.push(([cx0 - 2.0 * ts, tr[1] - 10.0 * ts], "P".into()));
        for (pos, s) in texts {
            sc.push_text(pos, ts, ink, s);
        }
        sc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_cover_the_half_and_normalise() {
        let mut h = Heatmap::new(1.0);
        assert_eq!((h.nx, h.ny), (53, 68));
        h.add_point(Vec2::new(0.0, -34.0));
        h.add_point(Vec2::new(52.5, 34.0));
        h.add_point(Vec2::new(-5.0, 0.0)); // clamped into the first column
        assert_eq!(h.samples, 3);
        assert_eq!(h.counts[0], 1);
        assert_eq!(h.counts[h.nx * h.ny - 1], 1);
        let s: f64 = h.distribution().iter().sum();
        assert!((s - 1.0).abs() < 1e-12);
    }

    #[test]
    fn viridis_ends_match_matplotlib() {
        assert_eq!(viridis(0.0), Rgba::rgb(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), Rgba::rgb(0xfd, 0xe7, 0x25));
    }
}
