"""docs/drawing.md: its Python examples print what the page says (doctest of each fenced block)."""

import doctest
import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "drawing.md"


def test_drawing_doc_examples_print_what_they_say():
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) >= 5
    parser, runner = doctest.DocTestParser(), doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    globs: dict = {}
    for i, block in enumerate(blocks):
        test = parser.get_doctest(block, globs, f"drawing.md block {i + 1}", str(DOC), 0)
        runner.run(test)
    assert runner.failures == 0 and runner.tries >= 15


def test_drawing_doc_images_exist():
    for name in re.findall(r"\]\(images/([^)]+)\)", DOC.read_text(encoding="utf-8")):
        assert (DOC.parent / "images" / name).is_file(), name
