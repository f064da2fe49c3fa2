from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TASKS = ["lift", "door", "pnp", "wipe", "stack", "nut", "cleanup", "peg"]


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch):
    """Compiled trees record paths as given; run every test from the repo root."""
    monkeypatch.chdir(ROOT)


@pytest.fixture
def domain_text():
    return (ROOT / "domains" / "robosuite.bdl").read_text()
