"""A real `hullopt serve` (SQLite in a temporary folder, empirical fidelity) and headless
Debian Chromium driven by Playwright; screenshots go to test-artefacts/ (gitignored)."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.support.processes import ROOT, Processes, free_port, wait_for

CHROMIUM = os.environ.get("HULLOPT_TEST_CHROMIUM", "/usr/bin/chromium")
#: This machine refuses outside connections; without these Chromium stalls on its own
#: network chatter (updates, sync, QUIC probes).
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
ARTEFACTS = ROOT / "test-artefacts"


@dataclass
class Server:
    base: str
    procs: Processes
    client: httpx.Client

    def post(self, path: str, body: dict[str, Any]) -> dict[str, Any]:
        r = self.client.post(path, json=body)
        assert r.status_code in (200, 201), r.text
        data: dict[str, Any] = r.json()
        return data

    def get(self, path: str) -> dict[str, Any]:
        r = self.client.get(path)
        assert r.status_code == 200, r.text
        data: dict[str, Any] = r.json()
        return data


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    here = tmp_path_factory.mktemp("serve")
    procs = Processes(here, {"HULLOPT_BROKER_URL": "redis://127.0.0.1:1/0"})
    port = free_port()
    env = {k: "" for k in ("HULLOPT_DATABASE_URL",) if k in os.environ}
    serve = procs.start(
        "serve",
        [sys.executable, "-m", "cli", "serve", "--port", str(port), "--workers", "1"],
        env=env,
        cwd=here,
    )
    base = f"http://127.0.0.1:{port}"

    def up() -> bool:
        assert serve.alive(), serve.log()
        try:
            return httpx.get(f"{base}/healthz", timeout=1).status_code == 200
        except httpx.HTTPError:
            return False

    try:
        wait_for(up, 90, "hullopt serve to answer")
        with httpx.Client(base_url=base, timeout=30) as client:
            yield Server(base, procs, client)
    finally:
        procs.stop_all()


@dataclass
class Browser:
    page: Any
    console_errors: list[str] = field(default_factory=list)


@pytest.fixture
def browser(tmp_path: Path) -> Iterator[Browser]:
    if not Path(CHROMIUM).is_file():
        pytest.fail(f"no Chromium at {CHROMIUM} (scripts/setup.sh --test installs it)")
    from playwright.sync_api import sync_playwright

    profile = tmp_path / "chromium-profile"
    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(profile),
            executable_path=CHROMIUM,
            args=CHROMIUM_ARGS,
            headless=True,
            viewport={"width": 1400, "height": 1000},
        )
        try:
            page = context.new_page()
            b = Browser(page)
            page.on(
                "console",
                lambda m: b.console_errors.append(m.text) if m.type == "error" else None,
            )
            page.on("pageerror", lambda e: b.console_errors.append(f"page error: {e}"))
            yield b
        finally:
            context.close()


def wait_js(page: Any, expression: str, timeout: float) -> None:
    """Wait until `expression` is truthy in the page (timeout in ms, as Playwright's), polled
    from here with `page.evaluate`. Playwright's own `wait_for_function` compiles a polled
    predicate with eval inside the page, which the page's Content-Security-Policy
    (`script-src 'self'`, api/headers.py) refuses, as it should for any page script."""
    deadline = time.monotonic() + timeout / 1000.0
    while not page.evaluate(expression):
        if time.monotonic() > deadline:
            raise AssertionError(f"not true within {timeout / 1000:g} s: {expression}")
        page.wait_for_timeout(100)


def screenshot(page: Any, name: str) -> Path:
    ARTEFACTS.mkdir(exist_ok=True)
    path = ARTEFACTS / f"{name}.png"
    page.screenshot(path=str(path), full_page=True)
    return path
