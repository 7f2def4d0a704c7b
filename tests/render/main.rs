//! The renderer and the viewer: scene contents on the CPU, pixels on the GPU (lavapipe in CI), the viewer's window under Xvfb.
//!
//! One test binary per layer (each links the crate once); the files are its modules.

#[path = "../common/mod.rs"]
mod common;

mod gpu;
mod scene;
mod viewer;
