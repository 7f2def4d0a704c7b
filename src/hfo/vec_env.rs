//! [`VecEnv`]: N environments stepped together, with a documented autoreset.
//!
//! # How it works
//! 1. Env `i` is seeded with `Seed(root).child(Stream::Env, i)`: per-env streams that never overlap.
//! 2. `step(actions)` steps every env (on rayon threads with the `parallel` feature; each env is
//!    independent, so results are bit-identical for any thread count) and copies observations,
//!    rewards and flags into flat buffers laid out `[env][agent][feature]`.
//! 3. Autoreset (same-step, like SB3's VecEnv):
//!
//! | mode | the step that ends an episode returns | the next step |
//! |---|---|---|
//! | `hfo` | `terminated`/`truncated` set, obs = the next episode's first observation (HFO already reset), `info.final_obs` = the terminal observation | continues the new episode |
//! | `clean` | `terminated`/`truncated` set, obs = the new episode's first observation after an automatic `reset(None)`; `info.final_obs` = the terminal observation | continues the new episode |

use crate::hfo::actions::Action;
use crate::hfo::env::{Env, EnvError, StepInfo};
use crate::hfo::tasks::{StepMode, TaskConfig};
use crate::seed::{Seed, Stream};

/// N environments of one task.
pub struct VecEnv {
    envs: Vec<Env>,
    obs: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    infos: Vec<StepInfo>,
    obs_per_env: usize,
    agents: usize,
    #[cfg(feature = "parallel")]
    pool: Option<rayon::ThreadPool>,
}

impl VecEnv {
    /// `n` envs of `task`; `threads` worker threads (1 = the calling thread; needs the `parallel`
    /// feature for more).
    pub fn new(task: &TaskConfig, n: usize, threads: usize) -> Result<VecEnv, EnvError> {
        #[cfg(not(feature = "parallel"))]
        let _ = threads;
        let envs: Vec<Env> = (0..n.max(1))
            .map(|_| Env::new(task.clone()))
            .collect::<Result<_, _>>()?;
        let agents = envs[0].agent_ids().len();
        let obs_per_env = envs[0].obs_dim() * agents;
        let n = envs.len();
        Ok(VecEnv {
            obs: vec![0.0; n * obs_per_env],
            rewards: vec![0.0; n * agents],
            terminated: vec![false; n],
            truncated: vec![false; n],
            infos: vec![StepInfo::default(); n],
            obs_per_env,
            agents,
            #[cfg(feature = "parallel")]
            pool: if threads > 1 {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .ok()
            } else {
                None
            },
            envs,
        })
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false (at least one env).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The envs.
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// Observation values per env (agents × obs_dim).
    pub fn obs_per_env(&self) -> usize {
        self.obs_per_env
    }

    /// Resets every env from the root seed.
    pub fn reset(&mut self, seed: u64) -> Result<&[f32], EnvError> {
        let root = Seed(seed);
        for (i, env) in self.envs.iter_mut().enumerate() {
            let (obs, info) = env.reset(Some(root.child(Stream::Env, i as u64).0))?;
            self.obs[i * self.obs_per_env..(i + 1) * self.obs_per_env].copy_from_slice(obs);
            self.infos[i] = info.clone();
        }
        Ok(&self.obs)
    }

    /// Steps every env. `actions` holds `agents` actions per env, env-major.
    pub fn step(&mut self, actions: &[Action]) -> Result<(), EnvError> {
        let a = self.agents;
        if actions.len() != a * self.envs.len() {
            return Err(EnvError::ActionCount {
                expected: a * self.envs.len(),
                got: actions.len(),
            });
        }
        let ope = self.obs_per_env;
        #[cfg(feature = "parallel")]
        if let Some(pool) = &self.pool {
            use rayon::prelude::*;
            let mut outs: Vec<Lane<'_>> = self
                .envs
                .iter_mut()
                .zip(self.obs.chunks_mut(ope))
                .zip(self.rewards.chunks_mut(a))
                .zip(self.infos.iter_mut())
                .map(|(((env, obs), rewards), info)| Lane {
                    env,
                    obs,
                    rewards,
                    info,
                    flags: (false, false),
                })
                .collect();
            let results: Vec<Result<(), EnvError>> = pool.install(|| {
                outs.par_iter_mut()
                    .zip(actions.par_chunks(a))
                    .map(|(lane, acts)| lane.step(acts))
                    .collect()
            });
            for (k, lane) in outs.iter().enumerate() {
                self.terminated[k] = lane.flags.0;
                self.truncated[k] = lane.flags.1;
            }
            return results.into_iter().collect();
        }
        let lanes = self
            .envs
            .iter_mut()
            .zip(self.obs.chunks_mut(ope))
            .zip(self.rewards.chunks_mut(a))
            .zip(self.infos.iter_mut());
        for (k, ((((env, obs), rewards), info), acts)) in lanes.zip(actions.chunks(a)).enumerate() {
            let mut lane = Lane {
                env,
                obs,
                rewards,
                info,
                flags: (false, false),
            };
            lane.step(acts)?;
            self.terminated[k] = lane.flags.0;
            self.truncated[k] = lane.flags.1;
        }
        Ok(())
    }

    /// Observations `[env][agent][feature]`.
    pub fn obs(&self) -> &[f32] {
        &self.obs
    }

    /// Rewards `[env][agent]`.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }

    /// Terminated flags per env.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }

    /// Truncated flags per env.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }

    /// Infos per env.
    pub fn infos(&self) -> &[StepInfo] {
        &self.infos
    }
}

/// One env with its slices of the output buffers.
struct Lane<'a> {
    env: &'a mut Env,
    obs: &'a mut [f32],
    rewards: &'a mut [f32],
    info: &'a mut StepInfo,
    flags: (bool, bool),
}

impl Lane<'_> {
    fn step(&mut self, actions: &[Action]) -> Result<(), EnvError> {
        let (term, trunc) = {
            let s = self.env.step(actions)?;
            self.obs.copy_from_slice(s.obs);
            self.rewards.copy_from_slice(s.rewards);
            self.info.clone_from(s.info);
            (s.terminated, s.truncated)
        };
        if (term || trunc) && self.env.task().step_mode == StepMode::Clean {
            self.info.final_obs = Some(self.obs.to_vec());
            let (o, _) = self.env.reset(None)?;
            self.obs.copy_from_slice(o);
        }
        self.flags = (term, trunc);
        Ok(())
    }
}
