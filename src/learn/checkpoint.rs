//! Checkpoints: one JSON file with the config, the task, the networks, the observation
//! normaliser, the optimiser states and the trainer's position (resumable). Written to a
//! temporary file and renamed, so an interrupted write never leaves a half file under the name.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::hfo::TaskConfig;
use crate::learn::Config;
use crate::learn::agent::Agent;
use crate::learn::nn::Adam;
use crate::seed::Rng;

/// Format version written in every checkpoint.
pub const VERSION: u32 = 1;

/// Optimiser states and the trainer's position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainState {
    /// Adam of π^d, π^c, V.
    pub adam: [Adam; 3],
    /// Env steps done.
    pub steps: u64,
    /// Updates done.
    pub updates: u64,
    /// The learner's RNG.
    pub rng: Rng,
}

/// A saved agent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// [`VERSION`].
    pub version: u32,
    /// Training configuration.
    pub config: Config,
    /// The task trained on.
    pub task: TaskConfig,
    /// Networks and observation normaliser.
    pub agent: Agent,
    /// Optimiser and position (absent in an export of the policy only).
    pub train: Option<TrainState>,
}

/// Checkpoint errors.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// No file at the path.
    #[error("checkpoint {0} does not exist")]
    Missing(String),
    /// Read/write failure.
    #[error("checkpoint {path}: {err}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        err: std::io::Error,
    },
    /// Not a valid checkpoint.
    #[error("checkpoint {path} is corrupt or not a halffield checkpoint: {msg}")]
    Corrupt {
        /// Path.
        path: String,
        /// What failed.
        msg: String,
    },
}

impl Checkpoint {
    /// Writes the checkpoint (atomically: temp file + rename).
    pub fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        let io = |err| CheckpointError::Io {
            path: path.display().to_string(),
            err,
        };
        let text = serde_json::to_string(self).map_err(|e| CheckpointError::Corrupt {
            path: path.display().to_string(),
            msg: e.to_string(),
        })?;
        crate::fsio::write_atomic(path, text.as_bytes()).map_err(|e| io(e.source))
    }

    /// Reads and checks a checkpoint.
    pub fn load(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let p = path.display().to_string();
        if !path.exists() {
            return Err(CheckpointError::Missing(p));
        }
        let text = std::fs::read_to_string(path).map_err(|err| CheckpointError::Io {
            path: p.clone(),
            err,
        })?;
        let c: Checkpoint = serde_json::from_str(&text).map_err(|e| CheckpointError::Corrupt {
            path: p.clone(),
            msg: e.to_string(),
        })?;
        let bad = |msg: String| CheckpointError::Corrupt {
            path: p.clone(),
            msg,
        };
        if c.version != VERSION {
            return Err(bad(format!("version {} (expected {VERSION})", c.version)));
        }
        let a = &c.agent;
        let consistent = a.norm.dim() == a.obs_dim()
            && a.pol_c.inp() == a.obs_dim()
            && a.val.inp() == a.obs_dim()
            && a.n_choices() == a.spec.choices.len()
            && a.n_params() == a.spec.param_len()
            && a.val.out() == 1 + a.n_choices()
            && [&a.pol_d, &a.pol_c, &a.val].iter().all(|m| {
                m.layers.windows(2).all(|w| w[0].out == w[1].inp)
                    && m.layers
                        .iter()
                        .all(|l| l.w.len() == l.inp * l.out && l.b.len() == l.out)
            });
        if !consistent {
            return Err(bad("network shapes do not match each other".into()));
        }
        Ok(c)
    }
}
