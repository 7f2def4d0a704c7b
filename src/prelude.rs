//! What a user of the environment imports: `use halffield::prelude::*;`.
//!
//! # How it works
//! It re-exports the types of the everyday loop (task, env, actions, statuses, policies and the
//! episode loop, seeds) and nothing internal; everything else is reached by its one module path.

pub use crate::agents::{
    Agent2dNpcs, Controls, EvalReport, Policy, PolicyInput, Rollout, StepView, builtin, evaluate,
    rollout,
};
pub use crate::hfo::{
    Action, Env, EnvError, FeatureSet, Status, Step, StepInfo, StepMode, TaskConfig, VecEnv,
};
pub use crate::seed::{Rng, Seed, Stream};
pub use crate::sim::{MatchState, Side, Vec2};
