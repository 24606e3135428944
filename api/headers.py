"""Security headers on every answer (the gate's refusals included).

- `X-Content-Type-Options: nosniff`: a browser takes each file as its declared type, so an
  uploaded name in a CSV or an SVG cannot be run as a script.
- `Content-Security-Policy`: scripts, styles and requests from this origin only, no plugins,
  no framing (`frame-ancestors 'none'`, and `X-Frame-Options: DENY` for older browsers).
  Images may also be `blob:` (the dashboard shows figures fetched with the key) and `data:`.
  The API docs (`/docs`) get the same, with inline styles allowed: Swagger UI sets them.
- `Cache-Control: private, no-store` on every answer that needed a key and set none itself,
  so no shared cache keeps a team's data (the render cache's files say `private, no-cache`).
- `Referrer-Policy: no-referrer`.
"""

from __future__ import annotations

from starlette.datastructures import MutableHeaders
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from api.gate import is_public

CSP = (
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; "
    "connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'self'; "
    "frame-ancestors 'none'"
)
DOCS_CSP = CSP.replace("style-src 'self'", "style-src 'self' 'unsafe-inline'")


class SecurityHeaders:
    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        path: str = scope["path"]
        docs = path == "/docs" or path.startswith("/docs/")
        private = not is_public(path)

        async def with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = MutableHeaders(scope=message)
                headers.setdefault("X-Content-Type-Options", "nosniff")
                headers.setdefault("Content-Security-Policy", DOCS_CSP if docs else CSP)
                headers.setdefault("X-Frame-Options", "DENY")
                headers.setdefault("Referrer-Policy", "no-referrer")
                if private:
                    headers.setdefault("Cache-Control", "private, no-store")
            await send(message)

        await self.app(scope, receive, with_headers)
