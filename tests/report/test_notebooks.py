"""Every notebook in notebooks/ executes without a failing cell.

Notebooks are stored as jupytext percent-format ``.py`` files without
outputs; each is converted with jupytext, executed with nbclient on a
kernel of the current interpreter, and any cell error fails the test.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.py"))


def _kernel_name() -> str:
    """A kernel that runs this interpreter (registered in the venv, or installed now for the user)."""
    from jupyter_client.kernelspec import KernelSpecManager, NoSuchKernel

    ksm = KernelSpecManager()
    try:
        spec = ksm.get_kernel_spec("python3")
        exe = spec.argv[0]
        if exe in ("python", "python3") or Path(exe).resolve() == Path(sys.executable).resolve():
            return "python3"
    except NoSuchKernel:
        pass
    from ipykernel.kernelspec import install

    install(user=True, kernel_name="ematk-test", display_name="ematk test")
    return "ematk-test"


def test_notebooks_found():
    names = [p.stem for p in NOTEBOOKS]
    assert names == ["01_paper_reproduction", "02_lab_file_to_modes", "03_identify_isolators"]


def _execute(nb, cwd: Path, monkeypatch) -> list[str]:
    """Run every cell of ``nb`` (errors do not stop the run); return one line per failing or unrun cell."""
    from nbclient import NotebookClient

    env_path = os.environ.get("PYTHONPATH", "")
    # the kernel inherits the environment: make the checkout importable and matplotlib headless
    monkeypatch.setenv("PYTHONPATH", f"{ROOT}{os.pathsep}{env_path}" if env_path else str(ROOT))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    # allow_errors=True: the client runs to the end and the errors are read from the outputs below
    # (with allow_errors=False it raises at the first error, and an error check after it is dead code)
    client = NotebookClient(nb, timeout=300, kernel_name=_kernel_name(), allow_errors=True,
                            resources={"metadata": {"path": str(cwd)}})
    client.execute()
    problems = []
    for i, c in enumerate(nb.cells):
        if c.cell_type != "code" or not c.source.strip():
            continue
        if c.get("execution_count") is None:
            problems.append(f"cell {i}: not executed")
        for o in c.get("outputs", []):
            if o.get("output_type") == "error":
                first = c.source.strip().splitlines()[0][:60]
                problems.append(f"cell {i} ({first!r}): {o.get('ename')}: {o.get('evalue')}")
    return problems


@pytest.mark.slow
def test_a_failing_cell_is_reported(monkeypatch, tmp_path):
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("x = 1"), nbformat.v4.new_code_cell("1 / 0"),
                nbformat.v4.new_code_cell("y = x + 1")]
    problems = _execute(nb, tmp_path, monkeypatch)
    assert len(problems) == 1 and problems[0].startswith("cell 1") and "ZeroDivisionError" in problems[0]


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, monkeypatch):
    import jupytext

    nb = jupytext.read(path)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "stored with outputs"
    t0 = time.perf_counter()
    problems = _execute(nb, path.parent, monkeypatch)
    print(f"{path.name}: {time.perf_counter() - t0:.1f} s")
    assert not problems, "\n".join(problems)
