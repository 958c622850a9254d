//! Hand-written small networks for the hot paths (PPO, reward model): an MLP with forward and
//! backward passes, orthogonal initialisation, Adam, gradient clipping. Checked against burn's
//! autodiff on the same weights (`tests/nn_matches_burn.rs`).

mod adam;
pub mod kernels;
mod mlp;

pub use adam::{Adam, clip_grad_norm};
pub use mlp::{Activation, Cache, LayerShape, Mlp, orthogonal_matrix};
