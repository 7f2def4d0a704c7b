//! Running observation normalisation (Welford/Chan parallel mean and variance), saved with the
//! model and frozen at evaluation.

use serde::{Deserialize, Serialize};

/// Per-feature running mean and variance; `normalize` gives `clip((x − mean) / √(var + ε))`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunningNorm {
    /// Per-feature means.
    pub mean: Vec<f64>,
    /// Per-feature (population) variances.
    pub var: Vec<f64>,
    /// Effective sample count (starts at ε so the first batch dominates).
    pub count: f64,
    /// Clip of the normalised values.
    pub clip: f32,
    /// False once frozen (evaluation): `update` does nothing.
    pub training: bool,
}

impl RunningNorm {
    /// Identity statistics for `dim` features.
    pub fn new(dim: usize) -> RunningNorm {
        RunningNorm {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 1e-4,
            clip: 10.0,
            training: true,
        }
    }

    /// Feature count.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Folds the rows of `x` (`[n][dim]`) into the statistics (no-op when frozen).
    pub fn update(&mut self, x: &[f32]) {
        let d = self.dim();
        if !self.training || d == 0 || x.is_empty() {
            return;
        }
        let n = (x.len() / d) as f64;
        for j in 0..d {
            let col = x.chunks(d).map(|r| r[j] as f64);
            let bm = col.clone().sum::<f64>() / n;
            let bv = col.map(|v| (v - bm) * (v - bm)).sum::<f64>() / n;
            let delta = bm - self.mean[j];
            let tot = self.count + n;
            let m2 = self.var[j] * self.count + bv * n + delta * delta * self.count * n / tot;
            self.mean[j] += delta * n / tot;
            self.var[j] = m2 / tot;
        }
        self.count += n;
    }

    /// Normalises `x` (`[n][dim]`) into `out`.
    pub fn normalize(&self, x: &[f32], out: &mut Vec<f32>) {
        let d = self.dim();
        out.clear();
        out.extend(x.iter().enumerate().map(|(i, &v)| {
            let j = i % d;
            (((v as f64 - self.mean[j]) / (self.var[j] + 1e-8).sqrt()) as f32)
                .clamp(-self.clip, self.clip)
        }));
    }
}
