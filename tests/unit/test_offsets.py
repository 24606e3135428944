"""Offset-table hulls and the least-squares fit of Eq. 1."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shared.designs import TABLE_1
from shared.hull import HullParameters, ParametricHull
from shared.offsets import OffsetHull, OffsetTableError, fit_eq1


def myring_profile(n: int = 120) -> tuple[np.ndarray, np.ndarray]:
    """Myring's (1976) body, the REMUS-type AUV shape: not of Eq. 1's family (its tail is a
    cubic with a tail cone angle), so Eq. 1 can only approximate it."""
    a, b, c, d, n_exp, theta = 0.191, 1.33, 0.654, 0.19, 2.0, math.radians(25)
    x = np.linspace(0.0, a + b + c, n)
    r = np.empty_like(x)
    nose = x <= a
    r[nose] = 0.5 * d * (1 - ((x[nose] - a) / a) ** 2) ** (1 / n_exp)
    mid = (x > a) & (x <= a + b)
    r[mid] = 0.5 * d
    t = x[x > a + b] - a - b
    r[x > a + b] = (
        0.5 * d
        - (3 * d / (2 * c**2) - math.tan(theta) / c) * t**2
        + (d / c**3 - math.tan(theta) / c**2) * t**3
    )
    return x, np.clip(r, 0.0, None)


def test_offset_hull_reproduces_the_parametric_hull():
    hull = TABLE_1["A1"].hull()
    x, r = hull.profile(121)
    table = OffsetHull(x, r)
    ref = hull.properties()
    got = table.properties()
    assert got.volume == pytest.approx(ref.volume, rel=2e-4)
    assert got.surface == pytest.approx(ref.surface, rel=2e-4)
    assert got.length == pytest.approx(ref.length)
    xs = np.linspace(0, hull.length, 997)
    assert np.max(np.abs(table.radius(xs) - hull.radius(xs))) < 1e-3


def test_interpolant_is_monotone_and_non_negative_between_rows():
    x = np.array([0.0, 0.05, 0.3, 1.0, 2.0, 2.9, 3.0])
    r = np.array([0.0, 0.06, 0.12, 0.14, 0.14, 0.03, 0.0])
    hull = OffsetHull(x, r)
    xs = np.linspace(0, 3, 3001)
    rs = hull.radius(xs)
    assert np.all(rs >= 0.0)
    assert np.all(np.diff(rs[xs <= 1.0]) >= -1e-12)  # rows rise: the curve never dips
    assert np.all(np.diff(rs[xs >= 2.0]) <= 1e-12)
    assert np.max(rs) <= 0.14 + 1e-12


def test_table_is_shifted_to_start_at_zero():
    hull = OffsetHull([1.0, 1.5, 2.5, 3.0], [0.0, 0.1, 0.1, 0.0])
    assert hull.length == pytest.approx(2.0)
    assert hull.radius(0.5) == pytest.approx(0.1)


@pytest.mark.parametrize(
    "x,r,message",
    [
        ([0, 1, 1, 2], [0, 0.1, 0.1, 0], "increase strictly"),
        ([0, 1, 2, 3], [0, -0.1, 0.1, 0], "r must be >= 0"),
        ([0, 1, 2, 3], [0, math.nan, 0.1, 0], "finite"),
        ([0, 1, 2], [0, 0.1, 0], "at least 4 rows"),
        ([0, 1, 2, 3], [0, 0, 0, 0], "some r must be > 0"),
        # Degenerate tables the outside review sent (issue 18): finite, increasing, and no hull.
        ([0, 1, 2, 1e308], [0, 0.1, 0.1, 0], "length .* must be 0.1 to 100 m, got 1e"),
        ([0, 1e-300, 2e-300, 3e-300], [0, 1e-300, 1e-300, 0], "length .* must be 0.1 to 100 m"),
        ([-1e308, 0, 1, 1e308], [0, 0.1, 0.1, 0], "must be 0.1 to 100 m, got inf"),
        ([0, 0.02, 0.04, 0.05], [0, 0.01, 0.01, 0], "must be 0.1 to 100 m, got 0.05"),
        ([0, 1, 1 + 1e-9, 3], [0, 0.1, 0.1, 0], r"row 2: x must be at least 1e-06 m past"),
        ([0, 1, 2, 3], [0, 1.0, 1.0, 0], "fineness ratio .* must be 2 to 50, got 1.5"),
        ([0, 1, 2, 3], [0, 0.01, 0.01, 0], "fineness ratio .* must be 2 to 50, got 150"),
    ],
)
def test_bad_tables_are_refused_with_the_row(x, r, message):
    with pytest.raises(OffsetTableError, match=message):
        OffsetHull(x, r)


def test_the_bounds_themselves_are_accepted():
    # A1-like proportions at both ends of the length range and of the fineness range.
    for length in (0.1, 100.0):
        OffsetHull([0, 0.3 * length, 0.6 * length, length], [0, 0.04 * length, 0.04 * length, 0])
    OffsetHull([0, 1, 2, 3], [0, 0.75, 0.75, 0])  # fineness 2
    OffsetHull([0, 2, 4, 6.25], [0, 0.0625, 0.0625, 0])  # fineness 50
    OffsetHull([0, 1, 1 + 1e-6, 3], [0, 0.1, 0.1, 0])  # stations 1 µm apart


def test_csv_parsing():
    text = "x,r\n0,0\n0.5,0.1\n2.5,0.1\n3,0\n"
    assert OffsetHull.from_csv(text).length == pytest.approx(3.0)
    with pytest.raises(OffsetTableError, match="line 3"):
        OffsetHull.from_csv("x,r\n0,0\n0.5,abc\n")


def test_fit_recovers_eq1_parameters():
    true = HullParameters(0.7, 1.2, 1.166, 0.15, 2.4, 3.1)
    x, r = ParametricHull(true).profile(150)
    fit = fit_eq1(OffsetHull(x, r))
    assert fit.rms_error < 1e-5
    for key, value in true.to_dict().items():
        assert getattr(fit.params, key) == pytest.approx(value, rel=2e-3), key
    assert fit.params.length == pytest.approx(true.length)


def test_fit_of_a_noisy_table_stays_close():
    rng = np.random.default_rng(3)
    true = TABLE_1["A1"].params
    x, r = ParametricHull(true).profile(200)
    r = np.clip(r + rng.normal(0, 2e-4, r.shape), 0, None)
    r[0] = r[-1] = 0.0
    fit = fit_eq1(OffsetHull(x, r))
    assert fit.rms_error < 5e-4
    assert fit.params.max_radius == pytest.approx(true.max_radius, rel=0.01)
    assert fit.params.nose_length == pytest.approx(true.nose_length, rel=0.05)


def test_fit_of_a_shape_outside_eq1_reports_its_error():
    x, r = myring_profile()
    table = OffsetHull(x, r)
    fit = fit_eq1(table)
    # Close overall but not exact: the Myring tail has a cone angle Eq. 1 cannot follow.
    assert 1e-5 < fit.rms_error < 3e-3
    assert fit.max_error >= fit.rms_error
    assert ParametricHull(fit.params).volume == pytest.approx(table.volume, rel=0.03)
