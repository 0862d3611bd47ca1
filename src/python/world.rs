//! `bumpsurf_rs.World` and `bumpsurf_rs.BumpSurface`: the static world as the planner
//! sees it.

use std::sync::Arc;

use bumpsurf::na::Point2;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

use crate::convert::{array1, array2, array3, matrix, rows, Matrix};
use crate::errors::{detached, guarded};
use crate::scenario::PyScenario;
use bumpsurf::geometry::Pose2;
use bumpsurf::world;

/// The static world of a scenario: obstacles, virtual obstacles closing narrow passages,
/// the normalisation and the Bump-Surface. Every figure is in world units.
#[pyclass(name = "World", module = "bumpsurf_rs", frozen)]
pub struct PyWorld {
    pub inner: Arc<world::World>,
}

fn polygons<'a, 'py>(
    py: Python<'py>,
    polys: impl Iterator<Item = &'a Vec<Point2<f64>>>,
) -> Vec<Bound<'py, PyArray2<f64>>> {
    polys
        .map(|p| array2(py, p.iter().flat_map(|q| [q.x, q.y]).collect(), 2))
        .collect()
}

#[pymethods]
impl PyWorld {
    #[new]
    fn new(py: Python<'_>, scenario: &PyScenario) -> PyResult<Self> {
        let scenario = scenario.inner.clone();
        let inner = detached(py, move || world::World::new(&scenario))?;
        Ok(PyWorld {
            inner: Arc::new(inner),
        })
    }

    /// `(xmin, ymin, xmax, ymax)`.
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let b = self.inner.bounds();
        (b.xmin, b.ymin, b.xmax, b.ymax)
    }

    /// The normalisation `world = origin + scale · unit`, as `(scale, (ox, oy))`.
    #[getter]
    fn normalization(&self) -> (f64, (f64, f64)) {
        let n = self.inner.normalization();
        (n.scale, (n.origin.x, n.origin.y))
    }

    /// The static obstacles, each an `(M, 2)` array, counter-clockwise.
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray2<f64>>> {
        polygons(py, self.inner.obstacles().polygons().iter())
    }

    /// The virtual obstacles that close narrow passages, each an `(M, 2)` array.
    #[getter]
    fn virtual_obstacles<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray2<f64>>> {
        polygons(
            py,
            self.inner.virtual_obstacles().iter().map(|v| &v.polygon),
        )
    }

    /// For each virtual obstacle: what it stands between and the gap it closes, as
    /// `(first, second, gap)` with `first`/`second` like `"obstacle 2"` or `"border left"`.
    #[getter]
    fn virtual_obstacle_sources(&self) -> Vec<(String, String, f64)> {
        self.inner
            .virtual_obstacles()
            .iter()
            .map(|v| {
                (
                    bumpsurf::cli::side_name(&v.between.0),
                    bumpsurf::cli::side_name(&v.between.1),
                    v.gap,
                )
            })
            .collect()
    }

    /// Clearance of the robot at each pose of an `(N, 3)` array `[x, y, theta]`: the
    /// distance from its rectangle to the nearest obstacle or the border, 0 when touching
    /// or overlapping. Virtual obstacles count unless `include_virtual` is false.
    #[pyo3(signature = (poses, include_virtual = true))]
    fn clearance<'py>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
        include_virtual: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let poses: Vec<Pose2> = rows("poses", &matrix("poses", poses)?, 3)?
            .into_iter()
            .map(|r| Pose2::new(r[0], r[1], r[2]))
            .collect();
        let world = self.inner.clone();
        let out = detached(py, move || {
            Ok(poses
                .iter()
                .map(|p| world.clearance(p, include_virtual))
                .collect())
        })?;
        Ok(array1(py, out))
    }

    /// The robot's rectangle at each pose: an `(N, 4, 2)` array of corners,
    /// counter-clockwise from the rear right.
    fn footprints<'py>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let rows = rows("poses", &matrix("poses", poses)?, 3)?;
        let fp = self.inner.footprint();
        let flat: Vec<f64> = rows
            .iter()
            .flat_map(|r| fp.corners(&Pose2::new(r[0], r[1], r[2])))
            .flat_map(|c| [c.x, c.y])
            .collect();
        Ok(array3(py, flat, (rows.len(), 4, 2)))
    }

    /// The Bump-Surface.
    fn bump_surface(&self) -> PyBumpSurface {
        PyBumpSurface {
            world: self.inner.clone(),
        }
    }

    fn __repr__(&self) -> String {
        let b = self.inner.bounds();
        format!(
            "World(bounds=({}, {}, {}, {}), obstacles={}, virtual_obstacles={}, grid={})",
            b.xmin,
            b.ymin,
            b.xmax,
            b.ymax,
            self.inner.obstacles().len(),
            self.inner.virtual_obstacles().len(),
            self.inner.bump_surface().ng()
        )
    }
}

/// The Bump-Surface of a world: a bi-quadratic B-spline surface whose height is 0 over free
/// space and positive over obstacles. Positions are in world units, heights in `[0, 1]`.
#[pyclass(name = "BumpSurface", module = "bumpsurf_rs", frozen)]
pub struct PyBumpSurface {
    world: Arc<world::World>,
}

impl PyBumpSurface {
    fn unit_points(&self, xy: &Matrix<'_>) -> PyResult<Vec<Point2<f64>>> {
        let n = self.world.normalization();
        Ok(rows("xy", xy, 2)?
            .into_iter()
            .map(|r| n.to_unit(&Point2::new(r[0], r[1])))
            .collect())
    }
}

#[pymethods]
impl PyBumpSurface {
    /// The grid size `Ng`.
    #[getter]
    fn ng(&self) -> usize {
        self.world.bump_surface().ng()
    }

    /// One knot span of the surface (the grid's cell), in world units.
    #[getter]
    fn cell(&self) -> f64 {
        self.world.bump_surface().cell() * self.world.normalization().scale
    }

    /// The control net as an `(Ng, Ng, 3)` array `[x, y, z]`, x and y in world units,
    /// `grid()[i, j]` at the i-th abscissa along x and the j-th along y.
    fn grid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let bump = self.world.bump_surface();
        let n = self.world.normalization();
        let flat = bump
            .net()
            .iter()
            .flat_map(|p| {
                let w = n.to_world(&Point2::new(p.x, p.y));
                [w.x, w.y, p.z]
            })
            .collect();
        array3(py, flat, (bump.ng(), bump.ng(), 3))
    }

    /// The surface's height `z` over each point of an `(N, 2)` array of world points.
    fn height<'py>(
        &self,
        py: Python<'py>,
        xy: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let points = self.unit_points(&matrix("xy", xy)?)?;
        let bump = self.world.bump_surface();
        Ok(array1(
            py,
            points.iter().map(|p| bump.height(p.x, p.y)).collect(),
        ))
    }

    /// The surface point `S` over each world point, `(N, 3)` `[x, y, z]` with x and y in
    /// world units: `S` reproduces `(x, y)` (local isometry).
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        xy: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guarded(|| {
            let points = self.unit_points(&matrix("xy", xy)?)?;
            let surface = self.world.bump_surface().surface();
            let n = self.world.normalization();
            let flat = points
                .iter()
                .flat_map(|p| {
                    let s = surface.evaluate(p.x, p.y);
                    let w = n.to_world(&Point2::new(s.x, s.y));
                    [w.x, w.y, s.z]
                })
                .collect();
            Ok(array2(py, flat, 3))
        })
    }
}
