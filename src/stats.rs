//! Interval estimates for success rates, shared by the evaluation, the plots and the tests.
//!
//! # How it works
//! [`wilson95`] is the Wilson score interval at z = 1.96 (95 %): unlike the normal approximation it
//! stays inside [0, 1] and is sensible at 0 or n successes, which is where goal rates of strong
//! and weak policies sit.

/// Wilson score interval for `k` successes in `n` trials at z = 1.96.
pub fn wilson95(k: u64, n: u64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_963_984_540_054_f64;
    let (n, p) = (n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * ((p * (1.0 - p) + z * z / (4.0 * n)) / n).sqrt() / denom;
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_closed_form_values() {
        // 16 goals in 2,000 trials: the HFO chase row's interval, 0.005–0.013.
        let [lo, hi] = wilson95(16, 2000);
        assert!(
            (lo - 0.00493).abs() < 5e-5 && (hi - 0.01296).abs() < 5e-5,
            "{lo} {hi}"
        );
        assert_eq!(wilson95(0, 0), [0.0, 1.0]);
        // 997/1000: [0.99123, 0.99898] (the standard Wilson score interval).
        let [lo, hi] = wilson95(997, 1000);
        assert!(
            (lo - 0.99123).abs() < 2e-4 && (hi - 0.99898).abs() < 2e-4,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson95(0, 10);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 1e-3, "{lo} {hi}");
        let [lo, hi] = wilson95(10, 10);
        assert!(
            (hi - 1.0).abs() < 1e-12 && (lo - 0.7225).abs() < 1e-3,
            "{lo} {hi}"
        );
    }
}
