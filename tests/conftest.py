import pytest

from tests.support.paths import ROOT


@pytest.fixture
def in_repo_root(monkeypatch):
    """Compiled trees record source paths as given; compiler tests run from the repo root."""
    monkeypatch.chdir(ROOT)
