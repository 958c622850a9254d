//! The preference losses and the per-pair τ solver (paper Sections 3.2–3.6, Appendix A).
//!
//! - [`bradley_terry`]: the baseline `-log σ(d)` (eq. 1–2).
//! - [`AdaptiveLoss`]: `-τ log σ(d/τ) + R(τ)` with the linear (eq. 4, 6) or quadratic
//!   (eq. 12) regulariser, its derivatives in τ and d, and τ solved per pair by the paper's
//!   projected Newton (eq. 8–9) or exactly ([`TauSolver`]).
//! - Batch forms over slices ([`AdaptiveLoss::batch_loss`]) and burn tensors
//!   ([`AdaptiveLoss::tensor_loss`]), with τ detached.
//!
//! ```
//! use adapref::loss::{AdaptiveConfig, TauSolver};
//! let loss = AdaptiveConfig::default().with_solver(TauSolver::Exact).build()?;
//! let pair = loss.eval(2.0); // τ* = 2 / c(0.1)
//! assert!((pair.tau - 2.119895).abs() < 1e-6);
//! # Ok::<(), adapref::loss::ConfigError>(())
//! ```

mod adaptive;
mod batch;
mod config;
pub(crate) mod kernels;
pub mod math;
mod root;
mod tensor;

pub use adaptive::{
    AdaptiveLoss, PairEval, PreferenceLoss, TauSolution, Termination, active_logit, bradley_terry,
    bradley_terry_grad,
};
pub use batch::BatchLoss;
pub use config::{AdaptiveConfig, ConfigError, Regularizer, TauSolver};
pub use tensor::{bradley_terry_mean, constant_like, to_host};
