"""docs/python.md's snippet runs as written (the fenced block after its marker comment)."""
import re

from conftest import SOURCE_DIR

MARKER = "<!-- python-snippet: executed by python/tests/test_docs_snippet.py -->"


def docs_snippet():
    text = (SOURCE_DIR / "docs" / "python.md").read_text()
    assert MARKER in text, "docs/python.md lost its Python snippet marker"
    found = re.search(r"```python\n(.*?)\n```", text[text.index(MARKER):], re.S)
    assert found, "no ```python block after the marker"
    return found.group(1)


def test_docs_snippet_runs(capsys):
    scope = {}
    exec(compile(docs_snippet(), "docs/python.md (snippet)", "exec"), scope)
    assert scope["grid"].shape[:2] == (16, 16) and scope["grid"].dtype.name == "float32"
    assert scope["step"].phase == "coarse" and len(scope["step"].matches) > 0
    assert scope["out"].valid and scope["out"].command.shape == (6,)
    assert scope["record"]["index"] == 3 and scope["record"]["method"] == "orb"
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("coarse ") and printed[1].startswith("max_iterations ")
