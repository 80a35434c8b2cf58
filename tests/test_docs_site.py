"""docs/check_site.py finds every page that would load from the network (the
docs must render offline, MathJax included)."""
import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def check_site():
    spec = importlib.util.spec_from_file_location("check_site", ROOT / "docs" / "check_site.py")
    if spec is None or not (ROOT / "docs" / "check_site.py").exists():
        pytest.skip("docs/check_site.py is not in this tree")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_network_loads_are_found(tmp_path, check_site):
    (tmp_path / "sub").mkdir()
    (tmp_path / "a.html").write_text(
        '<html><head><script defer src="_static/mathjax/tex-chtml.js"></script>'
        '<link rel="canonical" href="https://example.org/a.html">'
        '<a href="https://example.org">a link is no load</a></head></html>')
    assert check_site.network_loads(tmp_path) == []
    (tmp_path / "sub" / "b.html").write_text(
        '<script src="https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-chtml.js"></script>'
        "<link rel='stylesheet' href='//fonts.example.com/x.css'>")
    (tmp_path / "c.css").write_text("@import url(https://fonts.googleapis.com/css?f=x);")
    found = check_site.network_loads(tmp_path)
    assert len(found) == 3
    assert any("cdn.jsdelivr.net" in f for f in found)
    assert any("//fonts.example.com" in f for f in found)
    assert any(f.startswith("c.css") for f in found)
