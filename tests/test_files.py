"""Writing by rename (resetlab._files): complete, or the previous file untouched."""

import ast
from pathlib import Path

import pytest

import resetlab
from resetlab._files import atomic_open, write_text


def test_a_write_that_fails_leaves_the_previous_file_and_no_temporary(tmp_path):
    path = write_text(tmp_path / "sub" / "f.csv", "old\n")
    assert path.read_text() == "old\n"
    with pytest.raises(RuntimeError, match="while writing"):
        with atomic_open(path, newline="") as fh:
            fh.write("half of the new")
            raise RuntimeError("while writing")
    assert path.read_text() == "old\n"
    assert sorted(p.name for p in path.parent.iterdir()) == ["f.csv"]
    with atomic_open(path) as fh:
        fh.write("new ± 1\n")
    assert path.read_bytes() == "new ± 1\n".encode()


@pytest.mark.slow
def test_every_writer_of_the_library_writes_by_rename():
    """No module of lib/resetlab writes a file in place (write_text, or open for writing)
    but resetlab._files; the report writes its pages inside a folder it swaps in whole."""
    lib = Path(resetlab.__file__).resolve().parent
    allowed = {lib / "_files.py", lib / "paper" / "report.py",
               lib / "paper" / "report_notebooks.py"}
    bad = []
    for path in sorted(lib.rglob("*.py")):
        if path in allowed:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                name = node.func.attr
                mode = node.args[0].value if node.args and isinstance(
                    node.args[0], ast.Constant) else None
                if name in ("write_text", "write_bytes"):
                    bad.append(f"{path.relative_to(lib)}:{node.lineno} {name}")
                elif name == "open" and isinstance(mode, str) and mode[:1] in "wax":
                    bad.append(f"{path.relative_to(lib)}:{node.lineno} open({mode!r})")
    assert not bad, bad
