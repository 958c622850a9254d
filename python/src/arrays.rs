//! NumPy arrays in and out: float64 or float32 of any shape, read in place when contiguous
//! (the Python layer makes them so, copying only when the layout requires), computed in f64,
//! returned in the input's dtype and shape.

use numpy::{PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A read-only array of reward differences, either precision.
pub enum Floats<'py> {
    F64(PyReadonlyArrayDyn<'py, f64>),
    F32(PyReadonlyArrayDyn<'py, f32>),
}

impl<'py> Floats<'py> {
    /// Borrows `obj` as a float64 or float32 array.
    pub fn extract(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Self> {
        if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'py, f64>>() {
            return Ok(Floats::F64(a));
        }
        if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'py, f32>>() {
            return Ok(Floats::F32(a));
        }
        Err(PyTypeError::new_err(format!("{name}: expected a float64 or float32 NumPy array")))
    }

    /// The shape.
    pub fn shape(&self) -> Vec<usize> {
        match self {
            Floats::F64(a) => a.shape().to_vec(),
            Floats::F32(a) => a.shape().to_vec(),
        }
    }

    /// The values as f64: borrowed for a contiguous float64 array, converted otherwise.
    pub fn values(&self) -> std::borrow::Cow<'_, [f64]> {
        match self {
            Floats::F64(a) => match a.as_slice() {
                Ok(s) => s.into(),
                Err(_) => a.as_array().iter().copied().collect::<Vec<_>>().into(),
            },
            Floats::F32(a) => a.as_array().iter().map(|&x| f64::from(x)).collect::<Vec<_>>().into(),
        }
    }

    /// `values` in an array of this input's dtype and shape.
    pub fn like(&self, py: Python<'py>, values: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
        let shape = self.shape();
        Ok(match self {
            Floats::F64(_) => numpy::PyArray1::from_vec(py, values).reshape(shape)?.into_any(),
            Floats::F32(_) => {
                let v: Vec<f32> = values.into_iter().map(|x| x as f32).collect();
                numpy::PyArray1::from_vec(py, v).reshape(shape)?.into_any()
            }
        })
    }
}

/// The first non-finite entry of `values`, as a `ValueError` naming its flat index and value.
pub fn require_finite(values: &[f64], name: &str) -> PyResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(PyValueError::new_err(format!(
            "{name}[{i}] (flat index) = {} is not finite; expected finite numbers",
            values[i]
        ))),
    }
}
