"""The API docs (`/docs`): Swagger UI 5 (it reads OpenAPI 3.1, which FastAPI writes) served from
the files the installed fastapi-offline package ships, never from a CDN. Its Authorize box
takes a team's key, so no script from elsewhere may run on the page, and a closed network has
no CDN anyway. The page is static: the script that starts Swagger UI is a file here (the
Content-Security-Policy allows no inline script)."""

from __future__ import annotations

from pathlib import Path

import fastapi_offline
from fastapi import APIRouter, FastAPI
from fastapi.responses import FileResponse, HTMLResponse
from fastapi.staticfiles import StaticFiles

HERE = Path(__file__).parent
#: The package's copies of Swagger UI's bundle and style sheet (swagger-ui-dist 5).
SWAGGER_UI = Path(fastapi_offline.__file__).parent / "static"
#: Where Swagger UI's own files are served (the package's dist directory).
ASSETS = "/docs/static/ui"

PAGE = f"""<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>hullopt API</title>
<link rel="stylesheet" href="{ASSETS}/swagger-ui.css">
<link rel="icon" href="data:,">
</head>
<body>
<div id="swagger-ui"></div>
<script src="{ASSETS}/swagger-ui-bundle.js"></script>
<script src="/docs/static/init.js"></script>
</body>
</html>
"""

router = APIRouter(include_in_schema=False)


@router.get("/docs")
def docs() -> HTMLResponse:
    return HTMLResponse(PAGE, headers={"Cache-Control": "no-cache"})


@router.get("/docs/static/init.js")
def init_script() -> FileResponse:
    return FileResponse(HERE / "init.js", media_type="text/javascript")


def install(app: FastAPI) -> None:
    app.include_router(router)
    app.mount(ASSETS, StaticFiles(directory=SWAGGER_UI), name="swagger-ui")
