"""/docs in a real browser (issue 18): Swagger UI renders this server's operations from the
package's own files, under the Content-Security-Policy every answer carries, and the page asks
nothing of any other origin."""

from __future__ import annotations

import pytest

from tests.e2e.conftest import Browser, Server, screenshot

pytestmark = pytest.mark.e2e


def test_the_docs_render_from_this_server_only(server: Server, browser: Browser) -> None:
    page = browser.page
    requested: list[str] = []
    page.on("request", lambda r: requested.append(r.url))
    page.goto(f"{server.base}/docs")
    page.wait_for_selector(".opblock-summary-path", timeout=30_000)
    paths = page.locator(".opblock-summary-path").all_inner_texts()
    assert any("/studies" in p for p in paths), paths
    assert page.locator("button.authorize").count() == 1  # the box that takes a key
    screenshot(page, "docs")
    elsewhere = [u for u in requested if not u.startswith((server.base, "data:", "blob:"))]
    assert elsewhere == [], elsewhere
    # A script or style the policy refused would be a console error.
    assert browser.console_errors == [], browser.console_errors
