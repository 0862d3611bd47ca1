//! `bumpsurf_rs.BSplineCurve` and `bumpsurf_rs.BSplineSurface`: batch evaluation of the
//! library's clamped uniform B-splines on numpy arrays.

use bumpsurf::na::{Point2, Point3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::{array1, array2, matrix, rows, values, vector};
use crate::errors::{argument_error, guarded, int_in, py_error};
use bumpsurf::spline::{BSplineCurve, BSplineSurface};
use bumpsurf::Error;

/// The most points [`PyBSplineCurve::resample`] gives (64 MiB of coordinates).
const MAX_RESAMPLE: u64 = 1 << 22;

/// A clamped uniform B-spline curve in the plane over `s ∈ [0, 1]`.
#[pyclass(name = "BSplineCurve", module = "bumpsurf_rs", frozen)]
pub struct PyBSplineCurve {
    inner: BSplineCurve,
}

#[pymethods]
impl PyBSplineCurve {
    #[new]
    #[pyo3(signature = (control_points, degree = 2))]
    fn new(control_points: &Bound<'_, PyAny>, degree: i128) -> PyResult<Self> {
        let control_points = matrix("control_points", control_points)?;
        // The spline checks the range and says so; this only keeps the value a machine integer.
        let degree = int_in("degree", degree, 0, u64::from(u16::MAX))? as usize;
        guarded(|| {
            let points = rows("control_points", &control_points, 2)?
                .into_iter()
                .map(|r| Point2::new(r[0], r[1]))
                .collect();
            let inner = BSplineCurve::new(points, degree).map_err(|e| py_error(Error::from(e)))?;
            Ok(PyBSplineCurve { inner })
        })
    }

    /// The degree.
    #[getter]
    fn degree(&self) -> usize {
        self.inner.degree()
    }

    /// The control points, `(K, 2)`.
    #[getter]
    fn control_points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat = self
            .inner
            .control_points()
            .iter()
            .flat_map(|p| [p.x, p.y])
            .collect();
        array2(py, flat, 2)
    }

    /// The clamped uniform knot vector, `(K + degree + 1,)`.
    #[getter]
    fn knots<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.knots().to_vec())
    }

    /// Points `C(s)` for each parameter of `s`, `(N, 2)`.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        s: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = values("s", &vector("s", s)?)?;
        let flat = s.iter().flat_map(|&t| {
            let p = self.inner.evaluate(t);
            [p.x, p.y]
        });
        Ok(array2(py, flat.collect(), 2))
    }

    /// The `order`-th derivative `dᵏC/dsᵏ` at each parameter, `(N, 2)`.
    #[pyo3(signature = (s, order = 1))]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        s: &Bound<'py, PyAny>,
        order: i128,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let order = int_in("order", order, 0, 64)? as usize;
        let s = values("s", &vector("s", s)?)?;
        let flat = s.iter().flat_map(|&t| {
            let d = self.inner.derivative(t, order);
            [d.x, d.y]
        });
        Ok(array2(py, flat.collect(), 2))
    }

    /// The exact curvature `|x'y'' - y'x''| / |C'|³` at each parameter, `(N,)`.
    fn curvature<'py>(
        &self,
        py: Python<'py>,
        s: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = values("s", &vector("s", s)?)?;
        Ok(array1(
            py,
            s.iter().map(|&t| self.inner.curvature(t)).collect(),
        ))
    }

    /// The largest curvature over the whole curve and the parameter where it is reached.
    fn max_curvature(&self) -> (f64, f64) {
        self.inner.max_curvature()
    }

    /// The arc length.
    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// `n` points on the curve, from `C(0)` to `C(1)`, joined by equal chords: `(n, 2)`.
    fn resample<'py>(&self, py: Python<'py>, n: i128) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = int_in("n", n, 2, MAX_RESAMPLE)? as usize;
        let r = py.detach(|| self.inner.resample(n));
        Ok(array2(
            py,
            r.points.iter().flat_map(|p| [p.x, p.y]).collect(),
            2,
        ))
    }

    /// The parameters of the points of [`resample`](Self::resample), `(n,)`, increasing.
    fn resample_parameters<'py>(
        &self,
        py: Python<'py>,
        n: i128,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = int_in("n", n, 2, MAX_RESAMPLE)? as usize;
        Ok(array1(py, py.detach(|| self.inner.resample(n)).params))
    }
}

/// A clamped uniform B-spline surface in space over `(u, v) ∈ [0, 1]²`.
#[pyclass(name = "BSplineSurface", module = "bumpsurf_rs", frozen)]
pub struct PyBSplineSurface {
    inner: BSplineSurface,
}

#[pymethods]
impl PyBSplineSurface {
    /// `net` is an `(nu, nv, 3)` array of control points, `net[i, j]` the i-th along u.
    #[new]
    #[pyo3(signature = (net, degree_u = 2, degree_v = 2))]
    fn new(net: &Bound<'_, PyAny>, degree_u: i128, degree_v: i128) -> PyResult<Self> {
        let degree_u = int_in("degree_u", degree_u, 0, u64::from(u16::MAX))? as usize;
        let degree_v = int_in("degree_v", degree_v, 0, u64::from(u16::MAX))? as usize;
        guarded(|| {
            let array: numpy::PyArrayLike3<'_, f64, numpy::AllowTypeChange> = net.extract()?;
            let view = array.as_array();
            let (nu, nv, c) = view.dim();
            if c != 3 {
                return Err(argument_error(
                    "net",
                    format!("expected shape (nu, nv, 3), got ({nu}, {nv}, {c})"),
                ));
            }
            let points: Vec<Point3<f64>> = view
                .outer_iter()
                .flat_map(|row| {
                    row.outer_iter()
                        .map(|p| Point3::new(p[0], p[1], p[2]))
                        .collect::<Vec<_>>()
                })
                .collect();
            let inner = BSplineSurface::new(points, nu, nv, degree_u, degree_v)
                .map_err(|e| py_error(Error::from(e)))?;
            Ok(PyBSplineSurface { inner })
        })
    }

    /// Points `S(u, v)` for each row of an `(N, 2)` array of parameters, `(N, 3)`.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        uv: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let uv = rows("uv", &matrix("uv", uv)?, 2)?;
        let flat = uv.iter().flat_map(|r| {
            let p = self.inner.evaluate(r[0], r[1]);
            [p.x, p.y, p.z]
        });
        Ok(array2(py, flat.collect(), 3))
    }

    /// The partial derivative `∂^(du+dv) S / ∂u^du ∂v^dv` at each parameter pair, `(N, 3)`.
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        uv: &Bound<'py, PyAny>,
        du: usize,
        dv: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let uv = rows("uv", &matrix("uv", uv)?, 2)?;
        let flat = uv.iter().flat_map(|r| {
            let d = self.inner.derivative(r[0], r[1], du, dv);
            [d.x, d.y, d.z]
        });
        Ok(array2(py, flat.collect(), 3))
    }
}
