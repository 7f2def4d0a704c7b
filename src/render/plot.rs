//! Learning-curve figures drawn on the CPU (feature `render`, for its PNG writer and bitmap font):
//! success rate against env steps with a shaded Wilson 95 % band, as seed 000's Fig. 4 and 5.
//!
//! # How it works
//! 1. A [`Series`] is a list of [`CurvePoint`]s (x, y and the band's lower and upper edges);
//!    [`CurvePoint::wilson`] makes one from `k` successes in `n` episodes with [`wilson95`].
//! 2. [`learning_curve`] draws into an RGBA [`Frame`]: a white plot area with grid lines, the band
//!    of each series filled column by column (linear interpolation between points, 25 % opacity),
//!    the mean as a 2-px line, tick labels on both axes (x in K/M steps), axis labels, a title and
//!    a legend, all text in the 5×7 font of `font.rs`. No GPU is involved.
//! 3. [`Frame::save_png`] writes it.

use crate::render::Frame;
use crate::render::font;
use crate::stats::wilson95;

/// One point of a curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Env steps.
    pub x: f64,
    /// Success rate.
    pub y: f64,
    /// Lower edge of the band.
    pub lo: f64,
    /// Upper edge of the band.
    pub hi: f64,
}

impl CurvePoint {
    /// `k` successes out of `n` episodes at `x` steps, with the Wilson 95 % interval as the band.
    pub fn wilson(x: f64, k: u64, n: u64) -> CurvePoint {
        let [lo, hi] = wilson95(k, n);
        CurvePoint {
            x,
            y: if n > 0 { k as f64 / n as f64 } else { 0.0 },
            lo,
            hi,
        }
    }
}

/// A labelled curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points in increasing x.
    pub points: Vec<CurvePoint>,
}

/// Series colours (matplotlib's tab10 order).
const COLORS: [[u8; 3]; 6] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
];

struct Canvas {
    w: u32,
    h: u32,
    px: Vec<u8>,
}

impl Canvas {
    fn blend(&mut self, x: i64, y: i64, c: [u8; 3], a: f32) {
        if x < 0 || y < 0 || x >= self.w as i64 || y >= self.h as i64 {
            return;
        }
        let i = ((y as u32 * self.w + x as u32) * 4) as usize;
        for (p, &want) in self.px[i..i + 3].iter_mut().zip(&c) {
            let old = *p as f32;
            *p = (old + (want as f32 - old) * a).round() as u8;
        }
    }

    fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: [u8; 3]) {
        for y in y0..y1 {
            for x in x0..x1 {
                self.blend(x, y, c, 1.0);
            }
        }
    }

    fn text(&mut self, s: &str, x: f32, y: f32, scale: f32, c: [u8; 3]) {
        let mut dots = Vec::new();
        font::for_each_dot(s, [x, y], scale, |dx, dy| dots.push((dx, dy)));
        let k = scale.max(1.0).round() as i64;
        for (dx, dy) in dots {
            let (x0, y0) = (dx.round() as i64, dy.round() as i64);
            self.rect(x0, y0, x0 + k, y0 + k, c);
        }
    }

    /// A line of `width` px between two points (dense sampling; the figures are small).
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: [u8; 3], width: i64) {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1) * 2;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let x = (a.0 + (b.0 - a.0) * t).round() as i64;
            let y = (a.1 + (b.1 - a.1) * t).round() as i64;
            for dy in 0..width {
                for dx in 0..width {
                    self.blend(x + dx - width / 2, y + dy - width / 2, c, 1.0);
                }
            }
        }
    }
}

/// A tick step of 1, 2 or 5 × 10^k giving about `target` ticks over `range`.
fn nice_step(range: f64, target: f64) -> f64 {
    let raw = (range / target).max(1e-12);
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// `1500000` → `1.5M`, `200000` → `200K`.
pub fn steps_label(v: f64) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if v.abs() >= 1e6 {
        format!("{}M", trim(format!("{:.2}", v / 1e6)))
    } else if v.abs() >= 1e3 {
        format!("{}K", trim(format!("{:.1}", v / 1e3)))
    } else {
        format!("{v:.0}")
    }
}

/// Draws the success-rate curves (y in [0, 1], x from 0 to the largest step) into a frame.
pub fn learning_curve(series: &[Series], title: &str, width: u32, height: u32) -> Frame {
    let (w, h) = (width.max(200), height.max(150));
    let mut cv = Canvas {
        w,
        h,
        px: [255u8, 255, 255, 255].repeat((w * h) as usize),
    };
    let (left, right, top, bottom) = (70.0f64, 20.0f64, 58.0f64, 52.0f64);
    let (pw, ph) = (w as f64 - left - right, h as f64 - top - bottom);
    let x_max = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.x))
        .fold(0.0f64, f64::max)
        .max(1.0);
    let to_px = |x: f64, y: f64| -> (f64, f64) {
        (left + x / x_max * pw, top + (1.0 - y.clamp(0.0, 1.0)) * ph)
    };
    let grid = [225u8, 225, 225];
    let ink = [40u8, 40, 40];
    // Grid and y ticks.
    for i in 0..=5 {
        let y = i as f64 * 0.2;
        let (_, py) = to_px(0.0, y);
        cv.line((left, py), (left + pw, py), grid, 1);
        let label = format!("{y:.1}");
        let tw = font::text_width(&label, 2.0) as f64;
        cv.text(
            &label,
            (left - 8.0 - tw) as f32,
            (py - 7.0) as f32,
            2.0,
            ink,
        );
    }
    // x ticks.
    let step = nice_step(x_max, 5.0);
    let mut x = 0.0;
    while x <= x_max * 1.0001 {
        let (px, _) = to_px(x, 0.0);
        cv.line((px, top), (px, top + ph), grid, 1);
        cv.line((px, top + ph), (px, top + ph + 5.0), ink, 1);
        let label = steps_label(x);
        let tw = font::text_width(&label, 2.0) as f64;
        cv.text(
            &label,
            (px - tw / 2.0) as f32,
            (top + ph + 9.0) as f32,
            2.0,
            ink,
        );
        x += step;
    }
    // Bands, then lines on top.
    for (si, s) in series.iter().enumerate() {
        let c = COLORS[si % COLORS.len()];
        for pair in s.points.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (xa, _) = to_px(a.x, 0.0);
            let (xb, _) = to_px(b.x, 0.0);
            let (c0, c1) = (xa.round() as i64, xb.round() as i64);
            for col in c0..c1.max(c0 + 1) {
                let t = if c1 > c0 {
                    (col - c0) as f64 / (c1 - c0) as f64
                } else {
                    0.0
                };
                let lo = a.lo + (b.lo - a.lo) * t;
                let hi = a.hi + (b.hi - a.hi) * t;
                let (_, ylo) = to_px(0.0, lo);
                let (_, yhi) = to_px(0.0, hi);
                for row in yhi.round() as i64..=ylo.round() as i64 {
                    cv.blend(col, row, c, 0.25);
                }
            }
        }
    }
    for (si, s) in series.iter().enumerate() {
        let c = COLORS[si % COLORS.len()];
        for pair in s.points.windows(2) {
            cv.line(
                to_px(pair[0].x, pair[0].y),
                to_px(pair[1].x, pair[1].y),
                c,
                2,
            );
        }
        if s.points.len() == 1 {
            let p = to_px(s.points[0].x, s.points[0].y);
            cv.line(p, p, c, 4);
        }
    }
    // Frame of the plot area.
    cv.line((left, top), (left + pw, top), ink, 1);
    cv.line((left, top + ph), (left + pw, top + ph), ink, 1);
    cv.line((left, top), (left, top + ph), ink, 1);
    cv.line((left + pw, top), (left + pw, top + ph), ink, 1);
    // Labels, title, legend.
    let xl = "ENV STEPS";
    let tw = font::text_width(xl, 2.0) as f64;
    cv.text(
        xl,
        (left + pw / 2.0 - tw / 2.0) as f32,
        (h as f64 - 18.0) as f32,
        2.0,
        ink,
    );
    cv.text("SUCCESS RATE", 8.0, (top - 28.0) as f32, 2.0, ink);
    let tw = font::text_width(title, 2.0) as f64;
    cv.text(
        title,
        ((w as f64 - tw) / 2.0).max(4.0) as f32,
        6.0,
        2.0,
        ink,
    );
    let mut ly = top + ph - 20.0 - 18.0 * (series.len() as f64 - 1.0);
    for (si, s) in series.iter().enumerate() {
        let c = COLORS[si % COLORS.len()];
        let lx = left + pw - 12.0 - font::text_width(&s.label, 2.0) as f64 - 26.0;
        cv.rect(
            lx as i64,
            (ly + 4.0) as i64,
            (lx + 18.0) as i64,
            (ly + 10.0) as i64,
            c,
        );
        cv.text(&s.label, (lx + 24.0) as f32, ly as f32, 2.0, ink);
        ly += 18.0;
    }
    Frame {
        width: w,
        height: h,
        rgba: cv.px,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_and_line_are_drawn_where_the_data_says() {
        let pts: Vec<CurvePoint> = (0..=10)
            .map(|i| CurvePoint::wilson(i as f64 * 1e5, (i * 10) as u64, 100))
            .collect();
        let f = learning_curve(
            &[Series {
                label: "ha-ppo".into(),
                points: pts,
            }],
            "TEST",
            640,
            400,
        );
        assert_eq!(f.rgba.len(), 640 * 400 * 4);
        // Some pixels carry the series colour (line) and some its tint (band).
        let blue = f.rgba.chunks(4).filter(|p| p[..3] == COLORS[0]).count();
        assert!(blue > 500, "{blue}");
        assert_eq!(steps_label(1_500_000.0), "1.5M");
        assert_eq!(steps_label(200_000.0), "200K");
    }
}
