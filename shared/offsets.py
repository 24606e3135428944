"""Hulls given as offset tables (x, r), and the least-squares fit of Eq. 1 to one.

The table is interpolated with a monotone (PCHIP) interpolant of r², not of r: near a round
nose r ~ sqrt(x), so r is steep there while r² is nearly linear, and PCHIP on r² keeps every
monotone stretch of the table monotone and never dips below zero between non-negative rows.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import least_squares

from shared.hull import FloatArray, Hull, HullParameters, ParametricHull

#: Rows an offset table must have to describe nose, body and tail.
MIN_OFFSET_ROWS = 4
#: Length a hull may have, m: from a model in a tow tank to far beyond any AUV.
MIN_LENGTH = 0.1
MAX_LENGTH = 100.0
#: Fineness ratio L / (2 r_max) a hull may have: the paper's hulls are 5 to 15; beyond these
#: the mesher cannot resolve the body (a disc, a needle).
MIN_FINENESS = 2.0
MAX_FINENESS = 50.0
#: Stations must be this far apart, m: the cache key rounds x to 1e-9 m, and the mesher and
#: the CAD writers need distinct stations to draw between.
MIN_STATION_GAP = 1e-6


class OffsetTableError(ValueError):
    """An offset table that cannot describe a hull; the message names the row and the rule."""


class OffsetHull(Hull):
    """An axisymmetric hull interpolated from an offset table."""

    def __init__(self, x: Sequence[float] | FloatArray, r: Sequence[float] | FloatArray) -> None:
        xa = np.asarray(x, dtype=np.float64)
        ra = np.asarray(r, dtype=np.float64)
        _check_table(xa, ra)
        # x is shifted so the nose tip sits at 0, as Eq. 1's profile does.
        self._x = xa - xa[0]
        self._r = ra
        self._r2 = PchipInterpolator(self._x, ra**2, extrapolate=False)
        self._dr2 = self._r2.derivative()

    @classmethod
    def from_rows(cls, rows: Iterable[Sequence[float]]) -> OffsetHull:
        pairs = [tuple(row) for row in rows]
        for i, row in enumerate(pairs):
            if len(row) != 2:
                raise OffsetTableError(f"offsets row {i}: expected (x, r), got {len(row)} values")
        return cls([float(p[0]) for p in pairs], [float(p[1]) for p in pairs])

    @classmethod
    def from_csv(cls, text: str) -> OffsetHull:
        """Columns x,r in metres, with or without a header row."""
        rows: list[tuple[float, float]] = []
        for i, line in enumerate(csv.reader(io.StringIO(text))):
            if not line or all(not c.strip() for c in line):
                continue
            if i == 0 and not _is_number(line[0]):
                continue
            if len(line) < 2:
                raise OffsetTableError(f"offsets line {i + 1}: expected x,r")
            try:
                rows.append((float(line[0]), float(line[1])))
            except ValueError as exc:
                raise OffsetTableError(f"offsets line {i + 1}: not a number ({exc})") from None
        return cls.from_rows(rows)

    @classmethod
    def from_csv_file(cls, path: Path) -> OffsetHull:
        return cls.from_csv(path.read_text())

    @property
    def rows(self) -> list[tuple[float, float]]:
        return [(float(a), float(b)) for a, b in zip(self._x, self._r, strict=True)]

    @property
    def length(self) -> float:
        return float(self._x[-1])

    def breakpoints(self) -> list[float]:
        return [float(v) for v in self._x[1:-1]]

    def radius(self, x: FloatArray | float) -> FloatArray:
        xa = np.asarray(x, dtype=np.float64)
        r2: FloatArray = np.nan_to_num(np.asarray(self._r2(xa), dtype=np.float64), nan=0.0)
        return np.sqrt(np.clip(r2, 0.0, None))

    def slope(self, x: FloatArray | float) -> FloatArray:
        xa = np.asarray(x, dtype=np.float64)
        r = self.radius(xa)
        dr2 = np.nan_to_num(self._dr2(xa), nan=0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            slope: FloatArray = np.where(
                r > 0.0, dr2 / (2.0 * r), np.where(dr2 == 0.0, 0.0, np.inf)
            )
        return slope


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _check_table(x: FloatArray, r: FloatArray) -> None:
    if x.ndim != 1 or x.shape != r.shape:
        raise OffsetTableError("offsets: x and r must be equal-length lists")
    if len(x) < MIN_OFFSET_ROWS:
        raise OffsetTableError(f"offsets: at least {MIN_OFFSET_ROWS} rows, got {len(x)}")
    for i, (xi, ri) in enumerate(zip(x, r, strict=True)):
        if not (math.isfinite(xi) and math.isfinite(ri)):
            raise OffsetTableError(f"offsets row {i}: x and r must be finite")
        if ri < 0.0:
            raise OffsetTableError(f"offsets row {i}: r must be >= 0 m, got {ri}")
    steps = np.diff(x)
    bad = np.nonzero(steps <= 0.0)[0]
    if bad.size:
        raise OffsetTableError(f"offsets row {int(bad[0]) + 1}: x must increase strictly")
    if float(np.max(r)) <= 0.0:
        raise OffsetTableError("offsets: some r must be > 0 m")
    length = float(x[-1]) - float(x[0])  # Python floats: inf, not an overflow warning
    if not MIN_LENGTH <= length <= MAX_LENGTH:
        raise OffsetTableError(
            f"offsets: the hull's length (last x - first x) must be {MIN_LENGTH:g} to "
            f"{MAX_LENGTH:g} m, got {length:.6g} m"
        )
    close = np.nonzero(steps < 0.999 * MIN_STATION_GAP)[0]  # a little slack for rounding
    if close.size:
        raise OffsetTableError(
            f"offsets row {int(close[0]) + 1}: x must be at least {MIN_STATION_GAP:g} m past "
            f"the row before (distinct stations), got {float(steps[close[0]]):.3g} m"
        )
    fineness = length / (2.0 * float(np.max(r)))
    if not MIN_FINENESS <= fineness <= MAX_FINENESS:
        raise OffsetTableError(
            f"offsets: the fineness ratio length / (2 max r) must be {MIN_FINENESS:g} to "
            f"{MAX_FINENESS:g}, got {fineness:.3g}"
        )


@dataclass(frozen=True)
class Eq1Fit:
    """Least-squares fit of Eq. 1 to an offset table."""

    params: HullParameters
    rms_error: float  #: m, over the table's rows
    max_error: float  #: m

    def to_dict(self) -> dict[str, object]:
        return {
            "parameters": self.params.to_dict(),
            "rms_error": self.rms_error,
            "max_error": self.max_error,
        }


def fit_eq1(hull: OffsetHull, samples: int = 400) -> Eq1Fit:
    """Fit (L_f, L_a, n_f, n_a, r_m) with L fixed to the table's length.

    The residual is r_Eq1(x) - r_table(x) on points clustered at both ends, as the paper fitted
    A1 to Huang's offsets. Starts from several guesses, since the exponents trade off against the
    lengths and single starts can stall.
    """
    length = hull.length
    x, r_table = hull.profile(samples)
    r_peak = float(np.max(r_table))

    def model(v: FloatArray) -> FloatArray:
        lf, la, nf, na, rm = (float(c) for c in v)
        params = HullParameters.from_lengths(
            length=length,
            nose_length=lf,
            tail_length=min(la, length - lf),
            max_radius=rm,
            nose_exponent=nf,
            tail_exponent=na,
        )
        return ParametricHull(params).radius(x)

    def residual(v: FloatArray) -> FloatArray:
        lf, la = v[0], v[1]
        penalty = max(0.0, lf + la - length)  # keep L_m >= 0
        return np.append(model(v) - r_table, 10.0 * penalty)

    lower = np.array([1e-3 * length, 1e-3 * length, 0.5, 0.5, 0.5 * r_peak])
    upper = np.array([length, length, 20.0, 20.0, 1.5 * r_peak])
    best = None
    for lf0, la0, nf0, na0 in ((0.2, 0.4, 2.0, 2.0), (0.15, 0.3, 2.0, 3.0), (0.3, 0.3, 1.5, 1.5)):
        guess = np.array([lf0 * length, la0 * length, nf0, na0, r_peak])
        sol = least_squares(residual, guess, bounds=(lower, upper), x_scale="jac")
        if best is None or sol.cost < best.cost:
            best = sol
    assert best is not None
    lf, la, nf, na, rm = (float(c) for c in best.x)
    la = min(la, length - lf)
    params = HullParameters.from_lengths(
        length=length,
        nose_length=lf,
        tail_length=la,
        max_radius=rm,
        nose_exponent=nf,
        tail_exponent=na,
    )
    err = ParametricHull(params).radius(hull._x) - hull._r
    return Eq1Fit(
        params=params,
        rms_error=float(np.sqrt(np.mean(err**2))),
        max_error=float(np.max(np.abs(err))),
    )
