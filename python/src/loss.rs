//! The preference losses on arrays (paper Sections 3.2–3.6): Bradley–Terry `-log σ(d)` (eq. 1–2)
//! and the adaptive loss `min_τ -τ log σ(d/τ) + R(τ)` with τ solved per pair (eq. 4–9, 12), by
//! [`adapref::loss`]. Configs are checked by [`AdaptiveConfig::validate`]; its message becomes
//! the `ValueError`.

use adapref::loss::{AdaptiveConfig, Regularizer, TauSolver};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Floats, require_finite};

/// `-log σ(d)` per entry (eq. 1–2), in `d`'s dtype and shape.
#[pyfunction]
pub fn bradley_terry<'py>(py: Python<'py>, d: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map(py, d, adapref::loss::bradley_terry)
}

/// `∂/∂d -log σ(d) = -σ(-d)` per entry.
#[pyfunction]
pub fn bradley_terry_grad<'py>(py: Python<'py>, d: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map(py, d, adapref::loss::bradley_terry_grad)
}

fn map<'py>(py: Python<'py>, d: &Bound<'py, PyAny>, f: fn(f64) -> f64) -> PyResult<Bound<'py, PyAny>> {
    let d = Floats::extract(d, "d")?;
    let v = d.values();
    require_finite(&v, "d")?;
    let out = v.iter().map(|&x| f(x)).collect();
    d.like(py, out)
}

/// The library's default loss config as a dict (`AdaptiveLoss(**default_config())`).
#[pyfunction]
pub fn default_config(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    config_dict(py, &AdaptiveConfig::default())
}

fn config_dict<'py>(py: Python<'py>, c: &AdaptiveConfig) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("regularizer", c.regularizer.as_str())?;
    d.set_item("tau0", c.tau0)?;
    d.set_item("tau_max", c.tau_max)?;
    d.set_item("rho0", c.rho0)?;
    match c.solver {
        TauSolver::Exact => d.set_item("solver", "exact")?,
        TauSolver::Newton { iters, tau_init } => {
            d.set_item("solver", "newton")?;
            d.set_item("newton_iters", iters)?;
            d.set_item("tau_init", tau_init)?;
        }
    }
    Ok(d)
}

/// The adaptive loss with checked hyperparameters (eq. 4 linear, eq. 12 quadratic).
#[pyclass(module = "adapref._native", frozen)]
pub struct AdaptiveLoss {
    loss: adapref::loss::AdaptiveLoss,
}

#[pymethods]
impl AdaptiveLoss {
    /// Every argument left out takes the library's default (`default_config()`).
    #[new]
    #[pyo3(signature = (*, regularizer=None, tau0=None, tau_max=None, rho0=None, solver=None, newton_iters=None, tau_init=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        regularizer: Option<&str>,
        tau0: Option<f64>,
        tau_max: Option<f64>,
        rho0: Option<f64>,
        solver: Option<&str>,
        newton_iters: Option<u32>,
        tau_init: Option<f64>,
    ) -> PyResult<Self> {
        let base = AdaptiveConfig::default();
        let regularizer = match regularizer {
            None => base.regularizer,
            Some("linear") => Regularizer::Linear,
            Some("quadratic") => Regularizer::Quadratic,
            Some(other) => {
                return Err(PyValueError::new_err(format!(
                    "regularizer = {other:?}; expected \"linear\" or \"quadratic\""
                )));
            }
        };
        let (base_iters, base_init) = match base.solver {
            TauSolver::Newton { iters, tau_init } => (iters, tau_init),
            TauSolver::Exact => (3, 1.0),
        };
        let newton = TauSolver::Newton {
            iters: newton_iters.unwrap_or(base_iters),
            tau_init: tau_init.unwrap_or(base_init),
        };
        let solver = match solver {
            None if matches!(base.solver, TauSolver::Newton { .. }) => newton,
            None => base.solver,
            Some("newton") => newton,
            Some("exact") if newton_iters.is_some() || tau_init.is_some() => {
                return Err(PyValueError::new_err(
                    "newton_iters and tau_init set the projected Newton solver; solver = \"exact\" takes neither",
                ));
            }
            Some("exact") => TauSolver::Exact,
            Some(other) => {
                return Err(PyValueError::new_err(format!(
                    "solver = {other:?}; expected \"newton\" or \"exact\""
                )));
            }
        };
        let config = AdaptiveConfig {
            regularizer,
            tau0: tau0.unwrap_or(base.tau0),
            tau_max: tau_max.unwrap_or(base.tau_max),
            rho0: rho0.unwrap_or(base.rho0),
            solver,
        };
        let loss = config.build().map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(AdaptiveLoss { loss })
    }

    /// The config as a dict; `AdaptiveLoss(**loss.config)` builds the same loss.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        config_dict(py, self.loss.config())
    }

    /// `(τ0, τmax)`, the τ domain (τmax = inf for the quadratic regulariser).
    #[getter]
    fn domain(&self) -> (f64, f64) {
        self.loss.domain()
    }

    /// The configured solver's τ for every entry of `d` (the batch hot path).
    fn tau<'py>(&self, py: Python<'py>, d: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let d = Floats::extract(d, "d")?;
        let v = d.values();
        require_finite(&v, "d")?;
        let mut tau = vec![0.0; v.len()];
        py.detach(|| self.loss.solve_batch(&v, &mut tau));
        d.like(py, tau)
    }

    /// `(τ, ℓ(d, τ), ∂ℓ/∂d)` per entry with τ solved: `adapref tau --format csv`'s columns.
    fn eval<'py>(
        &self,
        py: Python<'py>,
        d: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let d = Floats::extract(d, "d")?;
        let v = d.values();
        require_finite(&v, "d")?;
        let rows: Vec<_> = py.detach(|| v.iter().map(|&x| self.loss.eval(x)).collect());
        let col = |f: fn(&adapref::loss::PairEval) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
        Ok((d.like(py, col(|r| r.tau))?, d.like(py, col(|r| r.loss))?, d.like(py, col(|r| r.grad))?))
    }

    /// `ℓ(d, τ)` per entry at the given τ (broadcast: same shape as `d`).
    fn value<'py>(
        &self,
        py: Python<'py>,
        d: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.at_tau(py, d, tau, |l, d, t| l.value(d, t))
    }

    /// `∂ℓ/∂d = -σ(-d/τ)` per entry at the given τ.
    fn grad<'py>(
        &self,
        py: Python<'py>,
        d: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.at_tau(py, d, tau, |l, d, t| l.grad_d(d, t))
    }

    /// The mean loss of eq. 6 over `d` with τ solved and detached: `(L, ∂L/∂d, τ)`, the gradient
    /// `-σ(-dᵢ/τᵢ)/N`.
    fn batch_loss<'py>(
        &self,
        py: Python<'py>,
        d: &Bound<'py, PyAny>,
    ) -> PyResult<(f64, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let d = Floats::extract(d, "d")?;
        let v = d.values();
        require_finite(&v, "d")?;
        let b = py.detach(|| self.loss.batch_loss(&v));
        Ok((b.loss, d.like(py, b.grad)?, d.like(py, b.tau)?))
    }

    fn __repr__(&self) -> String {
        format!("AdaptiveLoss({})", serde_json::to_string(self.loss.config()).unwrap_or_default())
    }
}

impl AdaptiveLoss {
    fn at_tau<'py>(
        &self,
        py: Python<'py>,
        d: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f: fn(&adapref::loss::AdaptiveLoss, f64, f64) -> f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let d = Floats::extract(d, "d")?;
        let t = Floats::extract(tau, "tau")?;
        if d.shape() != t.shape() {
            return Err(PyValueError::new_err(format!(
                "d has shape {:?} but tau has shape {:?}; expected the same shape",
                d.shape(),
                t.shape()
            )));
        }
        let (dv, tv) = (d.values(), t.values());
        require_finite(&dv, "d")?;
        require_finite(&tv, "tau")?;
        let (lo, hi) = self.loss.domain();
        if let Some(i) = tv.iter().position(|&x| x < lo || x > hi) {
            return Err(PyValueError::new_err(format!(
                "tau[{i}] (flat index) = {} is outside the domain [{lo}, {hi}]",
                tv[i]
            )));
        }
        let out = dv.iter().zip(tv.iter()).map(|(&x, &y)| f(&self.loss, x, y)).collect();
        d.like(py, out)
    }
}
