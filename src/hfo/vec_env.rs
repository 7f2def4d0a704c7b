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
            // One task per contiguous block of envs: a few rayon tasks per step, not one per env.
            let c = self.envs.len().div_ceil(pool.current_num_threads().max(1));
            return pool.install(|| {
                self.envs
                    .par_chunks_mut(c)
                    .zip(actions.par_chunks(c * a))
                    .zip(self.obs.par_chunks_mut(c * ope))
                    .zip(self.rewards.par_chunks_mut(c * a))
                    .zip(self.infos.par_chunks_mut(c))
                    .zip(self.terminated.par_chunks_mut(c))
                    .zip(self.truncated.par_chunks_mut(c))
                    .try_for_each(|((((((envs, acts), obs), rewards), infos), term), trunc)| {
                        step_block(
                            Block {
                                envs,
                                obs,
                                rewards,
                                infos,
                                term,
                                trunc,
                            },
                            acts,
                            a,
                            ope,
                        )
                    })
            });
        }
        let block = Block {
            envs: &mut self.envs,
            obs: &mut self.obs,
            rewards: &mut self.rewards,
            infos: &mut self.infos,
            term: &mut self.terminated,
            trunc: &mut self.truncated,
        };
        step_block(block, actions, a, ope)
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

/// A contiguous block of envs with their slices of the output buffers.
struct Block<'a> {
    envs: &'a mut [Env],
    obs: &'a mut [f32],
    rewards: &'a mut [f32],
    infos: &'a mut [StepInfo],
    term: &'a mut [bool],
    trunc: &'a mut [bool],
}

/// Steps every env of a block in order; `a` agents per env, `ope` observation values per env.
fn step_block(b: Block<'_>, actions: &[Action], a: usize, ope: usize) -> Result<(), EnvError> {
    for (k, env) in b.envs.iter_mut().enumerate() {
        let obs = &mut b.obs[k * ope..(k + 1) * ope];
        let rewards = &mut b.rewards[k * a..(k + 1) * a];
        let info = &mut b.infos[k];
        let (term, trunc) = {
            let s = env.step(&actions[k * a..(k + 1) * a])?;
            obs.copy_from_slice(s.obs);
            rewards.copy_from_slice(s.rewards);
            info.clone_from(s.info);
            (s.terminated, s.truncated)
        };
        if (term || trunc) && env.task().step_mode == StepMode::Clean {
            info.final_obs = Some(obs.to_vec());
            let (o, _) = env.reset(None)?;
            obs.copy_from_slice(o);
        }
        b.term[k] = term;
        b.trunc[k] = trunc;
    }
    Ok(())
}
