//! Plugging your own learner into halffield: a cross-entropy method (CEM) over linear policies,
//! written against the public API only, then judged with halffield's own evaluation and plot.
//!
//! What it shows, and why:
//! - **Driving [`VecEnv`] yourself.** Every member of the CEM population gets its own env of one
//!   `VecEnv`, so a whole generation is stepped as one batch (`step(&actions)` once per cycle for
//!   all candidates); `terminated` / `truncated` and `infos()[e].success` end and score episodes,
//!   and the autoreset starts the next one. Nothing here touches halffield's own learners.
//! - **Acting in HFO's parameterized action space** through [`ActionSpec::decode_unit`]: the
//!   policy outputs one score per action type (DASH, TURN, KICK) and parameters in [−1, 1].
//! - **Reusing the evaluation protocol**: the final policy implements [`Policy`], so
//!   [`evaluate`] gives the papers' numbers (success rate, Wilson 95 % interval, steps to goal,
//!   status counts) for it exactly as for the built-in learners, and [`wilson95`] scores the
//!   training generations.
//! - **Reusing the report plot** (`render` feature): the learning curve is drawn by
//!   `halffield::plot` (success vs env steps with a Wilson band), like `learning_curve.png` of
//!   `halffield train`.
//!
//! The task is `go-to-ball` (reach the ball within 200 cycles): a linear policy can solve it,
//! and the run takes a few seconds:
//!
//! ```sh
//! cargo run --release --example own_learner                      # 100 generations → runs/own-learner/
//! cargo run --release --example own_learner -- --generations 5 --out /tmp/cem
//! ```

use std::path::{Path, PathBuf};

use halffield::agents::{EvalReport, evaluate};
use halffield::agents::{Policy, PolicyInput};
use halffield::hfo::spec::ActionSpec;
use halffield::hfo::{Action, TaskConfig, VecEnv};
use halffield::seed::{Rng, Seed, Stream};
use halffield::stats::wilson95;

/// A linear policy: scores = W·[obs, 1]; the action type is the arg-max of the first three
/// scores, the parameters are tanh of the rest.
#[derive(Clone, Debug)]
pub struct Linear {
    /// Row-major weights, `outputs × (obs_dim + 1)`.
    pub w: Vec<f32>,
    /// Observation width.
    pub obs_dim: usize,
    spec: ActionSpec,
}

impl Linear {
    fn outputs(spec: &ActionSpec) -> usize {
        spec.choices.len() + spec.param_len()
    }

    /// Number of weights for `obs_dim` inputs.
    pub fn len(obs_dim: usize) -> usize {
        Linear::outputs(&ActionSpec::hfo_low_level()) * (obs_dim + 1)
    }

    /// The policy with weights `w`.
    pub fn new(w: Vec<f32>, obs_dim: usize) -> Linear {
        Linear {
            w,
            obs_dim,
            spec: ActionSpec::hfo_low_level(),
        }
    }

    /// The action for one observation.
    pub fn action(&self, obs: &[f32]) -> Action {
        let cols = self.obs_dim + 1;
        let score = |row: usize| -> f32 {
            let r = &self.w[row * cols..(row + 1) * cols];
            r[..self.obs_dim]
                .iter()
                .zip(obs)
                .map(|(a, b)| a * b)
                .sum::<f32>()
                + r[self.obs_dim]
        };
        let n = self.spec.choices.len();
        let k = (0..n)
            .max_by(|&a, &b| score(a).total_cmp(&score(b)))
            .unwrap_or(0);
        let unit: Vec<f64> = (0..self.spec.param_len())
            .map(|i| (score(n + i) as f64).tanh())
            .collect();
        self.spec.decode_unit(k, &unit).unwrap_or(Action::NoOp)
    }
}

impl Policy for Linear {
    fn act(&mut self, input: &PolicyInput<'_>, _rng: &mut Rng) -> Action {
        self.action(input.obs)
    }
}

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut Rng) -> f64 {
    let u1 = rng.uniform(1e-12, 1.0);
    let u2 = rng.uniform(0.0, 1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Settings of a run.
#[derive(Clone, Debug)]
pub struct Settings {
    /// CEM generations.
    pub generations: usize,
    /// Candidates per generation (= envs of the VecEnv).
    pub population: usize,
    /// Best candidates kept for the next mean and spread.
    pub elites: usize,
    /// Episodes per candidate and generation.
    pub episodes: usize,
    /// Episodes of the final evaluation.
    pub eval_episodes: u64,
    /// Root seed.
    pub seed: u64,
    /// Where the curve PNG and the evaluation JSON go (none: not written).
    pub out: Option<PathBuf>,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            generations: 100,
            population: 32,
            elites: 6,
            episodes: 2,
            eval_episodes: 1000,
            seed: 0,
            out: Some(PathBuf::from("runs/own-learner")),
        }
    }
}

/// One generation's training numbers: env steps so far, successes and episodes of the generation.
pub type Generation = (u64, u64, u64);

/// Runs the CEM and the final evaluation.
pub fn run(s: &Settings) -> Result<(Vec<Generation>, EvalReport), Box<dyn std::error::Error>> {
    if s.population == 0 || s.elites == 0 || s.elites > s.population || s.episodes == 0 {
        return Err("need population ≥ elites ≥ 1 and episodes ≥ 1".into());
    }
    let task = TaskConfig::preset("go-to-ball").ok_or("go-to-ball preset missing")?;
    let mut venv = VecEnv::new(&task, s.population, 1)?;
    let dim = venv.obs_per_env();
    let d = Linear::len(dim);
    let mut rng = Seed(s.seed).stream(Stream::Learner, 0);
    let mut mean = vec![0.0f32; d];
    let mut std = vec![0.5f32; d];
    let mut history = Vec::new();
    let mut steps = 0u64;
    let mut obs = venv.reset(Some(s.seed))?.to_vec();
    for g in 0..s.generations {
        // Sample the population around the mean.
        let cands: Vec<Linear> = (0..s.population)
            .map(|_| {
                let w = (0..d)
                    .map(|i| mean[i] + std[i] * normal(&mut rng) as f32)
                    .collect();
                Linear::new(w, dim)
            })
            .collect();
        // Step all candidates together until each has finished its episodes.
        let mut ret = vec![0.0f64; s.population];
        let mut done = vec![0usize; s.population];
        let (mut succ, mut eps) = (0u64, 0u64);
        let mut actions = vec![Action::NoOp; s.population];
        while done.iter().any(|&n| n < s.episodes) {
            for (e, a) in actions.iter_mut().enumerate() {
                *a = cands[e].action(&obs[e * dim..(e + 1) * dim]);
            }
            venv.step(&actions)?;
            steps += s.population as u64;
            for e in 0..s.population {
                if done[e] >= s.episodes {
                    continue; // finished: its extra steps are ignored
                }
                ret[e] += venv.rewards()[e] as f64;
                if venv.terminated()[e] || venv.truncated()[e] {
                    done[e] += 1;
                    eps += 1;
                    succ += u64::from(venv.infos()[e].success);
                }
            }
            obs.copy_from_slice(venv.obs());
        }
        history.push((steps, succ, eps));
        // Refit the mean and spread to the elites.
        let mut order: Vec<usize> = (0..s.population).collect();
        order.sort_by(|&a, &b| ret[b].total_cmp(&ret[a]));
        let elite = &order[..s.elites];
        let floor = 0.05 * (1.0 - g as f32 / s.generations as f32) + 0.01;
        for i in 0..d {
            let m = elite.iter().map(|&e| cands[e].w[i]).sum::<f32>() / s.elites as f32;
            let v = elite
                .iter()
                .map(|&e| (cands[e].w[i] - m).powi(2))
                .sum::<f32>()
                / s.elites as f32;
            mean[i] = m;
            std[i] = v.sqrt() + floor;
        }
        let [lo, hi] = wilson95(succ, eps);
        println!(
            "generation {g:>3}: {steps:>8} steps, success {:.2} [{lo:.2}, {hi:.2}], best return {:.2}",
            succ as f64 / eps.max(1) as f64,
            ret[order[0]] / s.episodes as f64
        );
    }
    // The final policy (the CEM mean), judged by halffield's evaluation protocol.
    let mut env = halffield::hfo::Env::new(task)?;
    let mut policy = Linear::new(mean, dim);
    let report = evaluate(
        &mut env,
        &mut policy,
        "cem-linear",
        s.eval_episodes,
        s.seed + 7,
        |_| {},
    )?;
    if let Some(out) = &s.out {
        std::fs::create_dir_all(out)?;
        std::fs::write(
            out.join("eval.json"),
            serde_json::to_string_pretty(&report)?,
        )?;
        plot(&history, out)?;
    }
    Ok((history, report))
}

#[cfg(feature = "render")]
fn plot(history: &[Generation], out: &Path) -> Result<(), Box<dyn std::error::Error>> {
    use halffield::render::plot::{CurvePoint, Series, learning_curve};
    let points = history
        .iter()
        .map(|&(x, k, n)| CurvePoint::wilson(x as f64, k, n))
        .collect();
    let series = [Series {
        label: "cem-linear".into(),
        points,
    }];
    learning_curve(&series, "CEM, LINEAR POLICY, GO-TO-BALL", 800, 480)
        .save_png(out.join("learning_curve.png"))?;
    Ok(())
}

#[cfg(not(feature = "render"))]
fn plot(_history: &[Generation], _out: &Path) -> Result<(), Box<dyn std::error::Error>> {
    println!("(no learning-curve PNG: built without the `render` feature)");
    Ok(())
}

#[allow(
    dead_code,
    reason = "tests/own_learner.rs includes this file as a module"
)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut s = Settings::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--generations" => s.generations = value("--generations")?.parse()?,
            "--seed" => s.seed = value("--seed")?.parse()?,
            "--out" => s.out = Some(PathBuf::from(value("--out")?)),
            other => {
                return Err(format!(
                    "unknown argument `{other}` (--generations N, --seed S, --out DIR)"
                )
                .into());
            }
        }
    }
    let (_, r) = run(&s)?;
    println!(
        "evaluation of the final policy: {} episodes, success {:.3} (Wilson 95 % [{:.3}, {:.3}]), {:.1} steps to the ball",
        r.episodes, r.success_rate, r.wilson95[0], r.wilson95[1], r.avg_steps_to_goal
    );
    if let Some(out) = &s.out {
        println!("files: {}/eval.json, learning_curve.png", out.display());
    }
    Ok(())
}
