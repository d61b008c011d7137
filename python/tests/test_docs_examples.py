# The Python examples of docs/python.md run as written: the notebook and the simulate example
# (not the cdpyr-style block, which shows another tool's code).
import os
import re

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
DOC = os.path.join(HERE, "..", "..", "docs", "python.md")


def blocks():
    text = open(DOC).read()
    cdpyr = text.index("The same in the style of cdpyr")
    found = [(m.start(), m.group(1)) for m in re.finditer(r"```python\n(.*?)```", text, re.S)]
    return [code for start, code in found if start < cdpyr]


def test_the_doc_has_its_examples():
    assert len(blocks()) == 2


def test_the_doc_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the notebook writes dexterity.png where it runs
    code = "".join(blocks())  # in order: the simulate example uses the notebook's import
    exec(compile(code, "docs/python.md examples", "exec"), {})
