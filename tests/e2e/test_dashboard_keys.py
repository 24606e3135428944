"""The dashboard with API keys, in headless Chromium against `hullopt serve --auth keys`: the
page asks for a key when the API answers 401, then shows the key's team's studies, and another
team's key shows none of them."""

from __future__ import annotations

import sys
from pathlib import Path

import httpx
import pytest

from cli import main
from tests.e2e.conftest import Browser, screenshot, wait_js
from tests.support.processes import Processes, free_port, wait_for

pytestmark = pytest.mark.e2e

WAIT = 120_000
STUDY = {"problem": "P1", "speeds": [2.152], "fidelity": "empirical", "population": 4,
         "generations": 1, "name": "red's hull"}


def make_key(capsys: pytest.CaptureFixture[str], db: str, team: str) -> str:
    assert main(["keys", "create", "--team", team, "--database", db, "--migrate"]) == 0
    return capsys.readouterr().out.strip()


def use_key(browser: Browser, key: str) -> None:
    page = browser.page
    if page.is_hidden("#key-panel"):
        page.click("#key-button")
    page.fill("#key-input", key)
    page.click("#key-form button[type=submit]")


def test_the_dashboard_uses_the_teams_key(
    tmp_path: Path, browser: Browser, capsys: pytest.CaptureFixture[str]
) -> None:
    db = f"sqlite:///{tmp_path / 'hullopt.db'}"
    red, blue = make_key(capsys, db, "red"), make_key(capsys, db, "blue")
    procs = Processes(tmp_path, {"HULLOPT_BROKER_URL": "redis://127.0.0.1:1/0"})
    port = free_port()
    serve = procs.start(
        "serve",
        [sys.executable, "-m", "cli", "serve", "--auth", "keys", "--database", db,
         "--port", str(port), "--workers", "1"],
        cwd=tmp_path,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        def up() -> bool:
            assert serve.alive(), serve.log()
            try:
                return httpx.get(f"{base}/healthz", timeout=1).status_code == 200
            except httpx.HTTPError:
                return False

        wait_for(up, 90, "hullopt serve to answer")
        r = httpx.post(f"{base}/studies", json=STUDY, timeout=30,
                       headers={"Authorization": f"Bearer {red}"})
        assert r.status_code == 201, r.text
        study_id = r.json()["id"]

        page = browser.page
        page.goto(f"{base}/ui/")
        wait_js(
            page,
            "document.querySelector('#banner').textContent.includes('needs an API key')",
            timeout=WAIT,
        )
        assert page.is_visible("#key-panel")
        use_key(browser, red)
        page.wait_for_selector(f"tr[data-study='{study_id}']", timeout=WAIT)
        assert "red's hull" in page.text_content("#app")
        screenshot(page, "dashboard-with-key")

        use_key(browser, blue)
        wait_js(
            page,
            f"!document.querySelector(\"tr[data-study='{study_id}']\")", timeout=WAIT
        )
        assert "red's hull" not in page.text_content("#app")
        page.goto(f"{base}/ui/#/studies/{study_id}")
        wait_js(
            page,
            "document.querySelector('#app').textContent.includes('no study')", timeout=WAIT
        )
        # The key never reaches the server's log.
        assert red not in serve.log() and blue not in serve.log()
    finally:
        procs.stop_all()
