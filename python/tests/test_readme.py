"""The README's Python snippets run and print the numbers the README shows: Fig. 2 and
Table 1 of the paper; for the OPW arm, the input joint jets of examples/ recovered."""

import contextlib
import io
import pathlib
import re

import numpy as np
import pytest

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"
NUMBER = re.compile(r"-?\d+\.?\d*(?:e[+-]?\d+)?|True|False")


def blocks(kind):
    return re.findall(r"```" + kind + r"\n(.*?)```", README.read_text(), re.S)


def tokens(text):
    return NUMBER.findall(text)


@pytest.mark.parametrize("block", [0, 1])
def test_readme_snippet_prints_what_the_readme_shows(block, monkeypatch):
    code, shown = blocks("python")[block], blocks("text")[block]
    monkeypatch.chdir(README.parents[1])  # the repository root: examples/ paths
    out = io.StringIO()
    with contextlib.redirect_stdout(out), np.printoptions():
        exec(compile(code, str(README), "exec"), {})
    got, want = tokens(out.getvalue()), tokens(shown)
    assert len(got) == len(want) >= 10, (out.getvalue(), shown)
    for g, w in zip(got, want):
        if w in ("True", "False"):
            assert g == w
        else:
            assert abs(float(g) - float(w)) <= 1e-9 * max(1.0, abs(float(w))), (g, w)
