"""Flow separation on the hull: where the wall shear runs against the body's axis.

A RANS result reports whether its flow separated and over how much of the hull: the x-extent
of the hull faces whose axial skin friction points upstream (reversed flow), as a fraction of
the hull length L. On a wedge that is the C_f along the meridian (workers/openfoam/results.py);
on the 3-D half domain the x-component of the wall shear on every hull face, a station counting
as reversed when any face around it is (lee-side separation at incidence starts on one side).

Two things are not separation and are left out:

* the faces within TIP_EXCLUSION of either tip. There the cells touch the axis, where the
  wedge (or the swept half domain) degenerates to a line and the face's tangent is ill defined;
  and a pointed tail's tip is a rear stagnation point, where the shear falls to zero and its
  sign on the last cell or two is the mesh's, not the flow's. The tail cells are 15 mm at
  rans-axi-coarse (surface_tip 0.005 L on A1) and 6 mm at rans-axi: 1 % of L (31 mm) covers
  the last two coarse cells and four resolved ones. Measured (docs/cfd.md, Separation): on A1,
  D5 and D6 the shear is positive on every face, tips included, so the exclusion decides no
  verdict there; on a separated stern it shortens the reported extent by what lies in the
  last 1 % (the P2 optimum at rans-3d-coarse: 4.6 % of L unexcluded, 3.6 % reported).
* |C_f| below REVERSED_CF: a shear that is zero for the purpose. The smallest attached C_f
  measured on A1 is 2.0e-4 (rans-axi-coarse, its last face) and 3.1e-4 (rans-axi),
  twenty to thirty times larger; reversed sterns reach -4e-4 to -2e-3.

This is the one place the criterion lives; the workers call it with their faces, and the
coordinator reads its verdict off the result (services/objectives.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

#: Fraction of the hull length at each tip whose faces are not judged (see the docstring).
TIP_EXCLUSION = 0.01
#: Skin friction coefficient (on ½ ρ U²) below which a face's shear counts as no shear.
REVERSED_CF = 1e-5

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Separation:
    separated: bool
    #: fraction of the hull length (x-extent) with reversed axial wall shear, 0..1
    extent: float
    #: x / L where reversed flow first appears (None when attached)
    start: float | None = None


def detect_separation(
    x_lo: Sequence[float] | FloatArray,
    x_hi: Sequence[float] | FloatArray,
    cf_axial: Sequence[float] | FloatArray,
    length: float,
    *,
    tip_exclusion: float = TIP_EXCLUSION,
    threshold: float = REVERSED_CF,
) -> Separation:
    """Separation from hull faces: each face's axial interval [x_lo, x_hi] (m from the nose tip)
    and its axial skin friction coefficient (friction on the hull along +x, on ½ ρ U²; < 0 is
    flow running upstream). The extent is the length of the union of the reversed faces'
    intervals, clipped to the judged part of the hull, over `length`."""
    lo = np.asarray(x_lo, dtype=np.float64)
    hi = np.asarray(x_hi, dtype=np.float64)
    cf = np.asarray(cf_axial, dtype=np.float64)
    if not (lo.shape == hi.shape == cf.shape) or lo.ndim != 1:
        raise ValueError("x_lo, x_hi and cf_axial must be 1-D arrays of one length")
    if not length > 0.0:
        raise ValueError(f"hull length must be > 0 m (got {length})")
    if not 0.0 <= tip_exclusion < 0.5:
        raise ValueError(f"tip_exclusion must be in [0, 0.5) (got {tip_exclusion})")
    first, last = tip_exclusion * length, (1.0 - tip_exclusion) * length
    centre = 0.5 * (lo + hi)
    judged = (centre >= first) & (centre <= last) & np.isfinite(cf)
    reversed_ = judged & (cf < -threshold)
    if not np.any(reversed_):
        return Separation(separated=False, extent=0.0)
    a = np.clip(lo[reversed_], first, last)
    b = np.clip(hi[reversed_], first, last)
    order = np.argsort(a)
    a, b = a[order], b[order]
    total, start, end = 0.0, float(a[0]), float(b[0])
    for s, e in zip(a[1:], b[1:], strict=True):
        if s > end:
            total += end - start
            start, end = float(s), float(e)
        else:
            end = max(end, float(e))
    total += end - start
    extent = min(1.0, total / length)
    return Separation(separated=extent > 0.0, extent=extent, start=float(a[0]) / length)


def separation_from_distribution(
    x: Sequence[float] | FloatArray, cf: Sequence[float] | FloatArray, length: float
) -> Separation:
    """Separation from a C_f distribution along the hull (x sorted, face centres): each sample
    stands for the interval between the midpoints to its neighbours, the end samples reaching
    the tips. For results that hold only the distribution (a wedge result read back)."""
    xs = np.asarray(x, dtype=np.float64)
    if xs.size == 0:
        return Separation(separated=False, extent=0.0)
    mid = 0.5 * (xs[1:] + xs[:-1])
    lo = np.concatenate([[0.0], mid])
    hi = np.concatenate([mid, [length]])
    return detect_separation(lo, hi, cf, length)
