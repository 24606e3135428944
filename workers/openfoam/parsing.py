"""Readers for what OpenFOAM writes: force.dat, yPlus.dat, solver logs and ASCII fields."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?nan|[-+]?inf"
_VEC = rf"\(\s*({_NUM})\s+({_NUM})\s+({_NUM})\s*\)"
_FORCE_LINE = re.compile(rf"^\s*({_NUM})\s+{_VEC}\s+{_VEC}\s+{_VEC}\s*$", re.IGNORECASE)


@dataclass(frozen=True)
class ForceHistory:
    """The forces function object's force.dat: one row per iteration, N, for the mesh as is
    (a wedge sector, not the full body)."""

    iteration: FloatArray
    total: FloatArray  #: (n, 3)
    pressure: FloatArray  #: (n, 3)
    viscous: FloatArray  #: (n, 3)

    def __len__(self) -> int:
        return len(self.iteration)

    @property
    def drag(self) -> FloatArray:
        """x force (the free stream is along +x), N."""
        return self.total[:, 0]

    def head(self, n: int) -> ForceHistory:
        """The first n rows."""
        return ForceHistory(self.iteration[:n], self.total[:n], self.pressure[:n],
                            self.viscous[:n])

    def until(self, iteration: float | None) -> ForceHistory:
        """The rows up to and including `iteration` (all of them for None)."""
        if iteration is None:
            return self
        return self.head(int(np.searchsorted(self.iteration, iteration, side="right")))


def parse_force_dat(text: str) -> ForceHistory:
    """Rows of ``time (total) (pressure) (viscous)``; comments and a half-written last line
    are skipped."""
    rows: list[list[float]] = []
    for line in text.splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        m = _FORCE_LINE.match(line)
        if m is None:
            continue
        rows.append([float(g) for g in m.groups()])
    a = np.asarray(rows, dtype=np.float64).reshape(-1, 10)
    return ForceHistory(a[:, 0], a[:, 1:4], a[:, 4:7], a[:, 7:10])


def read_force_dat(path: Path) -> ForceHistory:
    return parse_force_dat(path.read_text() if path.exists() else "")


@dataclass(frozen=True)
class YPlusStats:
    min: float
    max: float
    average: float


def parse_yplus_dat(text: str, patch: str) -> YPlusStats | None:
    """The last row for `patch` of yPlus.dat (``time patch min max average``)."""
    last: YPlusStats | None = None
    for line in text.splitlines():
        if line.lstrip().startswith("#"):
            continue
        parts = line.split()
        if len(parts) == 5 and parts[1] == patch:
            last = YPlusStats(float(parts[2]), float(parts[3]), float(parts[4]))
    return last


@dataclass(frozen=True)
class SolverLog:
    iterations: int  #: last "Time = n" seen
    execution_time: float | None  #: s, as the solver reported it
    fatal: str | None  #: first line of a FOAM FATAL ERROR / floating point exception
    non_finite: bool  #: nan or inf in a residual
    build: str | None  #: e.g. "OPENFOAM=1912 patch=200626"


_TIME = re.compile(r"^Time = (\d+)\s*$", re.MULTILINE)
_EXEC = re.compile(r"^ExecutionTime = ([0-9.eE+-]+) s", re.MULTILINE)
_BUILD = re.compile(r"^Build\s*:\s*(.+)$", re.MULTILINE)
_RESIDUAL_NONFINITE = re.compile(r"Initial residual = (?:-?nan|-?inf)", re.IGNORECASE)


def parse_solver_log(text: str) -> SolverLog:
    times = _TIME.findall(text)
    execs = _EXEC.findall(text)
    build = _BUILD.search(text)
    return SolverLog(
        iterations=int(times[-1]) if times else 0,
        execution_time=float(execs[-1]) if execs else None,
        fatal=_fatal(text),
        non_finite=bool(_RESIDUAL_NONFINITE.search(text)),
        build=build.group(1).strip() if build else None,
    )


_FRAME = re.compile(r"^#\d+\s+(.+?)(?: at |$)", re.MULTILINE)


def _fatal(text: str) -> str | None:
    """A one-line account of how the solver died, or None."""
    # (the banner mentions "Floating point exception trapping": match what a crash prints)
    for handler, what in (("sigFpe::sigHandler", "floating-point exception"),
                          ("sigSegv::sigHandler", "segmentation fault")):
        idx = text.find(handler)
        if idx >= 0:
            frames = [f.strip() for f in _FRAME.findall(text[idx:])]
            inner = next((f for f in frames if "Foam::" in f and "sig" not in f
                          and "printStack" not in f), None)
            return f"{what} (the solution blew up)" + (f" in {inner[:120]}" if inner else "")
    m = re.search(r"--> FOAM FATAL (?:IO )?ERROR:?\s*\n(.*?)(?:\n\s*\n|$)", text, re.DOTALL)
    if m:
        return "FOAM FATAL ERROR: " + " ".join(m.group(1).split())[:300]
    return None


def tail_lines(text: str, n: int = 40) -> str:
    return "\n".join(text.splitlines()[-n:])


# -- ASCII fields --------------------------------------------------------------------------

def _list_after(text: str, start: int) -> tuple[list[str], int]:
    """Items of the `N ( ... )` list that begins at or after `start`."""
    m = re.compile(r"(\d+)\s*\(").search(text, start)
    if m is None:
        raise ValueError("no list found")
    n = int(m.group(1))
    pos = m.end()
    items: list[str] = []
    depth = 0
    token_start = pos
    i = pos
    while len(items) < n:
        ch = text[i]
        if ch == "(":
            if depth == 0:
                token_start = i
            depth += 1
        elif ch == ")":
            if depth == 0:
                raise ValueError("list ended early")
            depth -= 1
            if depth == 0:
                items.append(text[token_start : i + 1])
        elif depth == 0 and not ch.isspace():
            j = i
            while not text[j].isspace() and text[j] != ")":
                j += 1
            items.append(text[i:j])
            i = j - 1
        i += 1
    return items, i


def _values(items: list[str]) -> FloatArray:
    if items and items[0].startswith("("):
        rows = [[float(v) for v in it.strip("()").split()] for it in items]
        return np.asarray(rows, dtype=np.float64)
    return np.asarray([float(v) for v in items], dtype=np.float64)


def read_internal_field(text: str, n_cells: int) -> FloatArray:
    """internalField of an ASCII vol field (uniform values are broadcast)."""
    m = re.search(r"internalField\s+(uniform|nonuniform)", text)
    if m is None:
        raise ValueError("no internalField")
    if m.group(1) == "uniform":
        rest = text[m.end():].split(";", 1)[0].strip()
        if rest.startswith("("):
            v = [float(x) for x in rest.strip("()").split()]
            return np.tile(np.asarray(v), (n_cells, 1))
        return np.full(n_cells, float(rest))
    items, _ = _list_after(text, m.end())
    return _values(items)


def read_patch_field(text: str, patch: str) -> FloatArray:
    """The `value` list of one patch in an ASCII field's boundaryField."""
    bf = text.find("boundaryField")
    m = re.compile(rf"\n\s*{re.escape(patch)}\s*\n\s*\{{").search(text, bf)
    if m is None:
        raise ValueError(f"patch {patch!r} not in boundaryField")
    v = re.compile(r"value\s+(uniform|nonuniform)").search(text, m.end())
    if v is None:
        raise ValueError(f"patch {patch!r} has no value")
    if v.group(1) == "uniform":
        raise ValueError(f"patch {patch!r} value is uniform; need face values")
    items, _ = _list_after(text, v.end())
    return _values(items)


def finite(values: FloatArray) -> bool:
    return bool(np.all(np.isfinite(values)))


def is_finite_number(x: float) -> bool:
    return math.isfinite(x)
