"""docs/performance.md's examples run and print what the page says (doctest)."""

import doctest
from pathlib import Path

PAGE = Path(__file__).resolve().parents[2] / "docs" / "performance.md"


def test_performance_page_examples():
    res = doctest.testfile(str(PAGE), module_relative=False, optionflags=doctest.ELLIPSIS)
    assert res.attempted >= 10
    assert res.failed == 0
