"""A hull for CAD: offset table (CSV), STL and STEP.

Units: the offset table is in metres, like everything in hullopt. STL and STEP are in
millimetres, the CAD convention: a STEP file declares its unit and gmsh's OpenCASCADE writer
declares millimetres, so the coordinates are written in millimetres to keep the hull its real
size; STL has no unit field, and millimetres is what CAD and slicers assume.

STL is a closed triangulated surface of revolution made here (numpy). STEP is a true solid:
the profile as B-splines (nose and tail separately, the parallel middle body as a line),
closed along the axis and revolved by OpenCASCADE through gmsh. gmsh keeps global state and is
not thread-safe, so STEP is written by a short child process (`python -m services.cad_step`):
an API thread never touches gmsh, and a geometry kernel failure cannot take the server down.
At most MAX_STEP_BUILDS children run at once (each takes a core while it runs); a request
past them is refused at once (`CadBusy`) rather than queued on the API's threads.
"""

from __future__ import annotations

import json
import math
import struct
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np

from shared.evaluation import HullSpec
from shared.hull import FloatArray, Hull, ParametricHull

MM = 1000.0
#: Points along the hull for STL and the offset table, and segments around it for STL.
AXIAL_POINTS = 241
AZIMUTH_SEGMENTS = 96
#: Seconds the STEP child may take (it takes about one on this machine).
STEP_TIMEOUT = 30.0
#: STEP children running at once, per API process (the host has two cores).
MAX_STEP_BUILDS = 2
_step_slots = threading.BoundedSemaphore(MAX_STEP_BUILDS)


class CadError(RuntimeError):
    """The geometry kernel could not make the file (it never will: the hull is the cause)."""


class CadBusy(RuntimeError):
    """Every STEP slot is taken; the same request may succeed later."""


def outline(hull: Hull, n: int = AXIAL_POINTS) -> tuple[FloatArray, FloatArray]:
    """(x, r) in metres from nose tip to tail tip, clustered toward both ends; for an Eq. 1
    hull with its breakpoints, so the parallel middle body stays straight (an offset table's
    breakpoints are its rows, which the clustered samples follow closely enough)."""
    x, _ = hull.profile(n)
    extra = hull.breakpoints() if isinstance(hull, ParametricHull) else []
    xs = np.unique(np.concatenate([x, np.asarray(extra, dtype=float)]))
    xs = xs[(xs >= 0.0) & (xs <= hull.length)]
    return xs, np.asarray(hull.radius(xs), dtype=float)


def offset_rows(hull: Hull, n: int = 201) -> list[tuple[float, float]]:
    x, r = outline(hull, n)
    return [(float(a), float(b)) for a, b in zip(x, r, strict=True)]


def stl_bytes(hull: Hull, name: str, azimuth: int = AZIMUTH_SEGMENTS) -> bytes:
    """Binary STL, millimetres, outward normals, closed (tips as fans, blunt ends capped)."""
    x, r = outline(hull)
    x, r = x * MM, r * MM
    theta = np.linspace(0.0, 2.0 * math.pi, azimuth, endpoint=False)
    cos, sin = np.cos(theta), np.sin(theta)
    tris: list[FloatArray] = []
    nxt = np.roll(np.arange(azimuth), -1)
    for i in range(len(x) - 1):
        a = _ring(x[i], r[i], cos, sin)
        b = _ring(x[i + 1], r[i + 1], cos, sin)
        if r[i] > 0.0:
            # Viewed from outside (+r), going +x then +theta is counter-clockwise.
            tris.append(np.stack([a, a[nxt], b], axis=1))
        if r[i + 1] > 0.0:
            tris.append(np.stack([a[nxt], b[nxt], b], axis=1))
    for end, sign in ((0, -1.0), (len(x) - 1, 1.0)):
        if r[end] > 0.0:  # a blunt end: a flat disc
            ring = _ring(x[end], r[end], cos, sin)
            centre = np.broadcast_to(np.array([x[end], 0.0, 0.0]), ring.shape)
            first, second = (ring, ring[nxt]) if sign > 0 else (ring[nxt], ring)
            tris.append(np.stack([centre, first, second], axis=1))
    if not tris:
        raise CadError("the hull has no surface at the sampled stations (every radius is 0)")
    triangles = np.concatenate(tris).astype(np.float64)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    header = f"hullopt {name} (units mm)".encode("ascii", "replace")[:80].ljust(80, b" ")
    record = np.zeros(
        len(triangles),
        dtype=[("n", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")],
    )
    record["n"] = normals
    record["v"] = triangles
    return header + struct.pack("<I", len(triangles)) + record.tobytes()


def _ring(x: float, r: float, cos: FloatArray, sin: FloatArray) -> FloatArray:
    return np.stack([np.full_like(cos, x), r * cos, r * sin], axis=1)


def step_bytes(spec: HullSpec, name: str) -> bytes:
    """A STEP (AP214) solid of the hull, millimetres, via gmsh/OpenCASCADE in a child."""
    if not _step_slots.acquire(blocking=False):
        raise CadBusy(f"{MAX_STEP_BUILDS} STEP exports are being made; try again shortly")
    try:
        return _step_child(spec, name)
    finally:
        _step_slots.release()


def _step_child(spec: HullSpec, name: str) -> bytes:
    with tempfile.TemporaryDirectory(prefix="hullopt-step-") as tmp:
        output = Path(tmp) / "hull.step"
        job = {"hull": spec.model_dump(mode="json"), "name": name, "output": str(output)}
        try:
            done = subprocess.run(
                [sys.executable, "-m", "services.cad_step"],
                input=json.dumps(job).encode(),
                capture_output=True,
                timeout=STEP_TIMEOUT,
                check=False,
            )
        except subprocess.TimeoutExpired:
            raise CadError(f"STEP export took longer than {STEP_TIMEOUT:.0f} s") from None
        if done.returncode != 0 or not output.is_file():
            tail = done.stderr.decode(errors="replace").strip().splitlines()[-1:] or ["?"]
            raise CadError(f"STEP export failed: {tail[0]}")
        return output.read_bytes()
