//! CPU triangulation: a [`Scene`] becomes one triangle list (one vertex buffer per frame).
//!
//! # How it works
//! 1. Every shape is mapped to pixels with [`Scene::to_px`] first, so stroke widths and circle
//!    segment counts are chosen in pixels (about one segment per 2 px of circumference).
//! 2. Discs are fans, rings are strips between r − w/2 and r + w/2, polylines are one quad per
//!    segment, text is one quad per font dot.
//! 3. Vertices are emitted in normalised device coordinates with `Unorm8x4` colours. With
//!    feathering on, every stroke and disc edge gets a 1-px band whose alpha falls to zero (epaint's
//!    approach), which anti-aliases at one sample per pixel; with MSAA, no coverage is computed here.

use crate::render::font;
use crate::render::scene::{Scene, Shape};
use crate::render::style::Rgba;

/// One vertex: position in normalised device coordinates and an sRGB colour.
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Vertex {
    /// x, y in [−1, 1] (y up).
    pub pos: [f32; 2],
    /// Straight-alpha sRGB colour.
    pub color: [u8; 4],
}

struct Tess<'a> {
    out: &'a mut Vec<Vertex>,
    sx: f32,
    sy: f32,
    feather: bool,
}

/// Feather width, px: coverage falls from full to zero across this band centred on the edge.
const FEATHER: f32 = 1.0;

fn clear(c: Rgba) -> Rgba {
    c.with_alpha(0)
}

fn scaled_alpha(c: Rgba, k: f32) -> Rgba {
    c.with_alpha((c.0[3] as f32 * k.clamp(0.0, 1.0)).round() as u8)
}

impl Tess<'_> {
    #[inline]
    fn v(&mut self, p: [f32; 2], c: Rgba) {
        self.out.push(Vertex {
            pos: [p[0] * self.sx - 1.0, 1.0 - p[1] * self.sy],
            color: c.0,
        });
    }
    fn tri(&mut self, a: [f32; 2], b: [f32; 2], c: [f32; 2], col: Rgba) {
        self.v(a, col);
        self.v(b, col);
        self.v(c, col);
    }
    fn quad(&mut self, a: [f32; 2], b: [f32; 2], c: [f32; 2], d: [f32; 2], col: Rgba) {
        self.tri(a, b, c, col);
        self.tri(a, c, d, col);
    }
    /// A quad with per-corner colours (a–b on one edge, d–c on the other).
    fn quad4(&mut self, p: [[f32; 2]; 4], c: [Rgba; 4]) {
        for i in [0, 1, 2, 0, 2, 3] {
            self.v(p[i], c[i]);
        }
    }
    /// A band between two parallel offsets of a path: `across` lists (offset, colour) pairs
    /// from one side to the other; consecutive pairs become quads.
    fn band(
        &mut self,
        a: [f32; 2],
        b: [f32; 2],
        na: [f32; 2],
        nb: [f32; 2],
        across: &[(f32, Rgba)],
    ) {
        for w in across.windows(2) {
            let ((o0, c0), (o1, c1)) = (w[0], w[1]);
            self.quad4(
                [
                    [a[0] + na[0] * o0, a[1] + na[1] * o0],
                    [b[0] + nb[0] * o0, b[1] + nb[1] * o0],
                    [b[0] + nb[0] * o1, b[1] + nb[1] * o1],
                    [a[0] + na[0] * o1, a[1] + na[1] * o1],
                ],
                [c0, c0, c1, c1],
            );
        }
    }
    /// The cross-section of a stroke of width `w`: solid core and, when feathering, fringes.
    fn profile(&self, w: f32, col: Rgba) -> Vec<(f32, Rgba)> {
        if !self.feather {
            return vec![(-w / 2.0, col), (w / 2.0, col)];
        }
        let f = FEATHER / 2.0;
        if w <= FEATHER {
            // Thinner than the fringe: a 1-px-wide tent whose peak alpha carries the coverage.
            let c = scaled_alpha(col, w / FEATHER);
            vec![(-FEATHER, clear(col)), (0.0, c), (FEATHER, clear(col))]
        } else {
            let h = w / 2.0;
            vec![
                (-h - f, clear(col)),
                (-h + f, col),
                (h - f, col),
                (h + f, clear(col)),
            ]
        }
    }
    fn rect(&mut self, min: [f32; 2], max: [f32; 2], col: Rgba) {
        self.quad(min, [max[0], min[1]], max, [min[0], max[1]], col);
    }
    fn segment(&mut self, a: [f32; 2], b: [f32; 2], w: f32, col: Rgba) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len < 1e-6 {
            return;
        }
        // Extend by half the width at both ends so that polyline corners close.
        let (ux, uy) = (dx / len, dy / len);
        let e = w * 0.5;
        let a = [a[0] - ux * e, a[1] - uy * e];
        let b = [b[0] + ux * e, b[1] + uy * e];
        let n = [-uy, ux];
        let prof = self.profile(w, col);
        self.band(a, b, n, n, &prof);
    }
}

fn segments(r_px: f32) -> usize {
    ((std::f32::consts::TAU * r_px / 2.0).ceil() as usize).clamp(12, 128)
}

/// Appends the triangles of `scene` to `out` (which is not cleared). With `feather`, discs,
/// rings and lines get 1-px alpha fringes (anti-aliasing without MSAA); rectangles and text stay
/// sharp (they tile: fringes would show seams between heatmap cells).
pub(crate) fn tessellate_into(scene: &Scene, out: &mut Vec<Vertex>, feather: bool) {
    let mut t = Tess {
        out,
        sx: 2.0 / scene.width.max(1) as f32,
        sy: 2.0 / scene.height.max(1) as f32,
        feather,
    };
    let k = scene.scale as f32;
    for s in &scene.shapes {
        match s {
            Shape::Rect { min, max, color } => {
                t.rect(scene.to_px(*min), scene.to_px(*max), *color);
            }
            Shape::PixelRect { min, max, color } => t.rect(*min, *max, *color),
            Shape::Disc {
                center,
                radius,
                color,
            } => {
                let c = scene.to_px(*center);
                let r = *radius as f32 * k;
                let n = segments(r);
                let f = if t.feather { FEATHER / 2.0 } else { 0.0 };
                let ri = (r - f).max(0.0);
                let at = |i: usize, rr: f32| {
                    let a = std::f32::consts::TAU * i as f32 / n as f32;
                    [c[0] + rr * a.cos(), c[1] + rr * a.sin()]
                };
                // A disc smaller than the fringe keeps its coverage in its alpha.
                let core = if t.feather && r < FEATHER {
                    scaled_alpha(*color, r / FEATHER)
                } else {
                    *color
                };
                for i in 0..n {
                    t.tri(c, at(i, ri), at(i + 1, ri), core);
                    if t.feather {
                        t.quad4(
                            [at(i, ri), at(i + 1, ri), at(i + 1, r + f), at(i, r + f)],
                            [core, core, clear(core), clear(core)],
                        );
                    }
                }
            }
            Shape::Ring {
                center,
                radius,
                width_px,
                color,
            } => {
                let c = scene.to_px(*center);
                let r = *radius as f32 * k;
                let prof = t.profile(*width_px, *color);
                let n = segments(r + width_px);
                let dir = |i: usize| {
                    let a = std::f32::consts::TAU * i as f32 / n as f32;
                    [a.cos(), a.sin()]
                };
                for i in 0..n {
                    let (d0, d1) = (dir(i), dir(i + 1));
                    let p0 = [c[0] + r * d0[0], c[1] + r * d0[1]];
                    let p1 = [c[0] + r * d1[0], c[1] + r * d1[1]];
                    t.band(p0, p1, d0, d1, &prof);
                }
            }
            Shape::Polyline {
                points,
                width_px,
                color,
                closed,
            } => {
                let px: Vec<[f32; 2]> = points.iter().map(|p| scene.to_px(*p)).collect();
                for w in px.windows(2) {
                    t.segment(w[0], w[1], *width_px, *color);
                }
                if *closed && px.len() > 2 {
                    t.segment(px[px.len() - 1], px[0], *width_px, *color);
                }
            }
            Shape::Text {
                pos,
                scale,
                color,
                text,
            } => {
                let s = *scale;
                font::for_each_dot(text, *pos, s, |x, y| {
                    t.rect([x, y], [x + s, y + s], *color);
                });
            }
        }
    }
}

impl Scene {
    /// The scene's triangles (three vertices each, in normalised device coordinates), as the
    /// renderer draws them; `feather` adds the 1-px alpha fringes of the CPU-adapter path.
    pub fn tessellate(&self, feather: bool) -> Vec<Vertex> {
        tessellate(self, feather)
    }
}

/// The triangles of `scene` as a fresh vector.
pub(crate) fn tessellate(scene: &Scene, feather: bool) -> Vec<Vertex> {
    let mut v = Vec::with_capacity(8192);
    tessellate_into(scene, &mut v, feather);
    v
}
