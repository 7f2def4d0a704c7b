//! HFO's client side: the env's Gymnasium-style contract, the feature vectors against HFO's own, actions, the vectorised env, and the feature table's documentation.
//!
//! One test binary per layer (each links the crate once); the files are its modules.

#[path = "../common/mod.rs"]
mod common;

mod actions;
mod alloc;
mod docs_features;
mod env_conformance;
mod features_oracle;
mod fuzz;
mod snapshot;
mod vec_env;
