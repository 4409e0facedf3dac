"""The README and docs/ are rendered from docs/src/ and docs/numbers.json, never edited.

Every number a reader sees comes from ``tools/docs_numbers.py measure``; a page that no
longer matches its template and the recorded numbers fails here with the command to run.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location("docs_numbers",
                                                  ROOT / "tools" / "docs_numbers.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_page_is_its_rendered_template():
    tool = _tool()
    pages = tool.pages()
    assert ROOT / "README.md" in pages and len(pages) >= 10
    stale = [str(p.relative_to(ROOT)) for p, text in pages.items()
             if not p.exists() or p.read_text(encoding="utf-8") != text]
    assert not stale, f"stale pages (run python tools/docs_numbers.py render): {stale}"


def test_every_number_says_when_and_where_it_was_measured():
    tool = _tool()
    numbers = tool.load_numbers()
    for section, entry in numbers.items():
        assert entry["measured"] and entry["machine"], section
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "measured by `python tools/docs_numbers.py measure`" in readme


def test_a_missing_number_is_an_error_not_a_blank():
    tool = _tool()
    try:
        tool.fill("{{ runs.no_such_thing }}", tool.load_numbers(), "t.md")
    except SystemExit as err:
        assert "no_such_thing" in str(err)
    else:
        raise AssertionError("a missing number must fail")
