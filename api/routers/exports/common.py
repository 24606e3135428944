"""What the export routes share: formats and their media types, the render cache, and the
responses for a table, a figure and a hull."""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any, Literal

from fastapi import HTTPException, Path, Request, Response
from matplotlib.figure import Figure

from api.render_cache import RenderCache, Unrenderable, cached_response
from api.routers.studies import NOT_FOUND
from services import cad, plots, tables
from shared.db.models import Study
from shared.designs import TABLE_1
from shared.evaluation import HullSpec
from shared.hull import Hull

TableName = Literal["generations", "candidates", "best"]
TableFormat = Literal["csv", "json"]
PlotName = Literal["convergence", "variables", "profile"]
PlotFormat = Literal["svg", "png"]
HullFormat = Literal["csv", "stl", "step"]
DesignName = Annotated[
    str, Path(pattern="^(" + "|".join(TABLE_1) + ")$", description="a Table 1 design")
]

MEDIA = {
    "csv": "text/csv; charset=utf-8",
    "json": "application/json",
    "svg": "image/svg+xml",
    "png": "image/png",
    "stl": "model/stl",
    "step": "model/step",
}


def content(*kinds: str) -> dict[int | str, dict[str, Any]]:
    return {
        200: {"content": {MEDIA[k].split(";")[0]: {} for k in kinds}},
        304: {"description": "not modified (ETag)"},
        **NOT_FOUND,
    }


def render_cache(request: Request) -> RenderCache:
    cache: RenderCache | None = getattr(request.app.state, "render_cache", None)
    if cache is None:
        cache = request.app.state.render_cache = RenderCache()
    return cache


def table_response(table: tables.Table, fmt: str, filename: str) -> Response:
    return Response(
        table.render(fmt),  # type: ignore[arg-type]
        media_type=MEDIA[fmt],
        headers={"Content-Disposition": f'attachment; filename="{filename}.{fmt}"'},
    )


def version(study: Study) -> str:
    # Figures and tables of a study change only when a generation commits.
    return f"{study.id}:{study.generations_done}:{study.best_fitness!r}"


def figure_response(
    request: Request, key: str, figure: Callable[[], Figure], fmt: PlotFormat, filename: str,
    download: bool,
) -> Response:
    """A figure rendered once per `key` (the render cache; ETag), as an attachment named
    `filename.fmt` when asked."""
    return cached_response(
        request, render_cache(request), key, lambda: plots.render(figure, fmt), MEDIA[fmt],
        f"{filename}.{fmt}" if download else None,
    )


def hull_response(
    request: Request, spec: HullSpec, name: str, fmt: str, filename: str
) -> Response:
    """The hull as a file. `name` goes into the file (the STL header, the STEP product), so it
    is part of the render cache's key: the same geometry asked for by two teams under two names
    is two entries, and neither team's file carries the other's name."""
    try:
        hull: Hull = spec.build()
    except ValueError as exc:  # a table stored before the checks on the way in were tightened
        raise HTTPException(status_code=422, detail=f"hull: {exc}") from None
    geometry = str(spec.canonical())
    if fmt == "csv":
        rows = spec.offsets if spec.offsets is not None else cad.offset_rows(hull)
        return table_response(tables.offsets_table(list(rows), name), "csv", filename)

    def make() -> bytes:
        try:
            if fmt == "stl":
                return cad.stl_bytes(hull, name)
            return cad.step_bytes(spec, name)
        except cad.CadBusy as exc:  # not kept: the same request may succeed in a moment
            raise HTTPException(
                status_code=503, detail=f"hull: {exc}", headers={"Retry-After": "5"}
            ) from None
        except cad.CadError as exc:
            raise Unrenderable(f"hull: {exc}") from None

    return cached_response(
        request, render_cache(request), f"hull:{fmt}:{name}:{geometry}", make, MEDIA[fmt],
        f"{filename}.{fmt}",
    )
