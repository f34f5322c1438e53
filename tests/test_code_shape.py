"""Shape of the source, read with ``ast``: no function longer than one screen-and-a-bit.

A function of more than ``MAX_FUNCTION_LINES`` lines (decorators excluded, docstring included)
mixes several steps that each deserve a name; split it into helpers named after those steps.
"""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "src" / "finder"
MAX_FUNCTION_LINES = 80


def long_functions(root: Path = PKG, limit: int = MAX_FUNCTION_LINES) -> list[tuple[int, str]]:
    out = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = (node.end_lineno or node.lineno) - node.lineno + 1
                if lines > limit:
                    out.append((lines, f"{path.relative_to(root.parent)}:{node.lineno} {node.name}"))
    return sorted(out, reverse=True)


def test_the_measure_sees_a_long_function(tmp_path):
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_FUNCTION_LINES))
    (tmp_path / "m.py").write_text(f"def short():\n    return 1\n\n\ndef long():\n{body}\n", encoding="utf-8")
    assert [name.split()[-1] for _, name in long_functions(tmp_path)] == ["long"]


def test_no_function_is_longer_than_the_limit():
    found = long_functions()
    assert not found, f"functions over {MAX_FUNCTION_LINES} lines: " + "; ".join(f"{n} ({k})" for k, n in found)
