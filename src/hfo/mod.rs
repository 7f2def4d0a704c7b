//! `hfo`: HFO's client side over [`crate::sim`] — what an HFO agent observes and does.
//!
//! - [`features`]: the low-level and high-level state vectors of `HFOEnvironment::getState()`.

pub mod features;
