"""B-spline curves and surfaces against scipy.interpolate.BSpline on random control points."""

from __future__ import annotations

import bumpsurf_rs as bs
import numpy as np
import pytest
from scipy.interpolate import BSpline


def clamped_knots(n: int, p: int) -> np.ndarray:
    return np.r_[[0.0] * p, np.linspace(0.0, 1.0, n - p + 1), [1.0] * p]


@pytest.mark.parametrize("degree", [1, 2, 3, 4])
def test_curve_matches_scipy(rng: np.random.Generator, degree: int) -> None:
    for _ in range(20):
        k = int(rng.integers(degree + 1, 13))
        cps = rng.uniform(-5, 5, size=(k, 2))
        ours = bs.BSplineCurve(cps, degree=degree)
        ref = BSpline(clamped_knots(k, degree), cps, degree)
        np.testing.assert_allclose(ours.knots, ref.t, atol=1e-15)
        s = np.r_[0.0, rng.uniform(0, 1, 200), 1.0]
        np.testing.assert_allclose(ours.evaluate(s), ref(s), rtol=0, atol=1e-12)
        for order in range(1, degree + 1):
            scale = np.abs(ref.derivative(order)(s)).max()
            np.testing.assert_allclose(
                ours.derivative(s, order),
                ref.derivative(order)(s),
                rtol=0,
                atol=1e-12 * max(1, scale),
            )
        if degree >= 2:
            d1, d2 = ref.derivative(1)(s), ref.derivative(2)(s)
            kappa = (
                np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3
            )
            np.testing.assert_allclose(ours.curvature(s), kappa, rtol=1e-10, atol=1e-12)


def test_max_curvature_bounds_dense_samples(rng: np.random.Generator) -> None:
    for _ in range(30):
        cps = rng.uniform(0, 10, size=(8, 2))
        ours = bs.BSplineCurve(cps)
        ref = BSpline(clamped_knots(8, 2), cps, 2)
        s = np.linspace(0, 1, 20001)
        d1, d2 = ref.derivative(1)(s), ref.derivative(2)(s)
        kappa = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3
        kmax, at = ours.max_curvature()
        assert kmax >= kappa.max() * (1 - 1e-12)
        # and it is attained: the curvature at the reported parameter is the maximum
        assert ours.curvature(np.array([at]))[0] == pytest.approx(kmax, rel=1e-9)
        assert kmax <= kappa.max() * 1.05 or np.isinf(kmax)


def test_resample_gives_equal_chords_on_the_curve(rng: np.random.Generator) -> None:
    for _ in range(20):
        cps = rng.uniform(0, 10, size=(int(rng.integers(3, 10)), 2))
        curve = bs.BSplineCurve(cps)
        ref = BSpline(clamped_knots(len(cps), 2), cps, 2)
        # Equal chords exist (and are unique) when a chord is shorter than the tightest
        # turn's radius: pick n so that it is at most half that radius.
        dense = np.linspace(0, 1, 20001)
        d1, d2 = ref.derivative(1)(dense), ref.derivative(2)(dense)
        speed = np.linalg.norm(d1, axis=1)
        kappa = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / speed**3
        length = float(np.sum(speed[:-1] * np.diff(dense)))
        n = max(int(rng.integers(2, 200)), int(np.ceil(2 * length * kappa.max())) + 1)
        if n > 5000:
            continue  # a cusp: no chord is short enough
        pts = curve.resample(n)
        params = curve.resample_parameters(n)
        assert pts.shape == (n, 2)
        np.testing.assert_allclose(pts, ref(params), atol=1e-12)
        np.testing.assert_allclose(pts[0], cps[0], atol=1e-12)
        np.testing.assert_allclose(pts[-1], cps[-1], atol=1e-12)
        chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        np.testing.assert_allclose(chords, chords.mean(), rtol=1e-9)
        assert np.all(np.diff(params) > 0)


def test_length_matches_dense_polyline(rng: np.random.Generator) -> None:
    cps = rng.uniform(0, 10, size=(8, 2))
    ref = BSpline(clamped_knots(8, 2), cps, 2)
    pts = ref(np.linspace(0, 1, 400001))
    dense = np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
    assert bs.BSplineCurve(cps).length() == pytest.approx(dense, rel=1e-8)


@pytest.mark.parametrize(("du", "dv"), [(2, 2), (3, 2), (1, 3)])
def test_surface_matches_scipy_tensor_product(rng: np.random.Generator, du: int, dv: int) -> None:
    nu, nv = int(rng.integers(du + 1, 10)), int(rng.integers(dv + 1, 10))
    net = rng.uniform(-1, 1, size=(nu, nv, 3))
    surface = bs.BSplineSurface(net, degree_u=du, degree_v=dv)
    uv = np.r_[[[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]], rng.uniform(0, 1, size=(300, 2))]
    bu = BSpline.design_matrix(uv[:, 0], clamped_knots(nu, du), du).toarray()
    bv = BSpline.design_matrix(uv[:, 1], clamped_knots(nv, dv), dv).toarray()
    expected = np.einsum("ni,nj,ijc->nc", bu, bv, net)
    np.testing.assert_allclose(surface.evaluate(uv), expected, atol=1e-12)
    # first partial derivatives, through scipy's derivative of each basis
    tu = clamped_knots(nu, du)
    dbu = np.stack(
        [BSpline(tu, np.eye(nu)[i], du).derivative(1)(uv[:, 0]) for i in range(nu)], axis=1
    )
    expected_du = np.einsum("ni,nj,ijc->nc", dbu, bv, net)
    np.testing.assert_allclose(surface.derivative(uv, 1, 0), expected_du, atol=1e-10)


def test_bad_control_points_raise_argument_error() -> None:
    with pytest.raises(bs.ArgumentError, match="control_points"):
        bs.BSplineCurve(np.zeros((2, 2)), degree=2)
    with pytest.raises(bs.ArgumentError, match="control_points"):
        bs.BSplineCurve(np.zeros((4, 3)))
    with pytest.raises(bs.ArgumentError, match="finite"):
        bs.BSplineCurve(np.array([[0, 0], [1, np.nan], [2, 0]]))
