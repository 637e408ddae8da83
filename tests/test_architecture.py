"""Import architecture of ematk, checked from the source with :mod:`ast`.

Every module under ``ematk/`` is parsed and every ``import`` / ``from ...
import`` statement is collected, including the lazy ones inside functions and
methods (only imports under ``if TYPE_CHECKING:`` are left out: they never run).
An edge ``A -> B`` means module A imports module B (``from pkg import name``
is an edge to ``pkg.name`` when that is a module, else to ``pkg``).  Importing
a submodule also runs its parent packages' ``__init__``; those implicit edges
are not counted, so a package ``__init__`` that re-exports its submodules is
no cycle by itself.

Rules:

* no import cycle between modules;
* ``ematk/report/`` never imports ``ematk/commands/``;
* ``ematk/io/`` imports no package above it (beam, modal, update, report,
  commands, acquire, simulate, cli);
* nothing but ``ematk/commands/`` and ``ematk/cli.py`` imports ``ematk/commands/``;
* no module is over 1000 lines.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "ematk"

#: Known edges in files owned by other engineers, to be removed by the lead after the merge.
#: Each entry is (importer, imported); an allowed edge is left out of the graph.  Keep this
#: list empty when the cycles are gone: an entry that no longer exists fails the test.
KNOWN_EDGES: frozenset[tuple[str, str]] = frozenset()  # none left: add an edge here only with a comment and an issue

#: Packages that ematk.io must not import (they all sit above it).
ABOVE_IO = ("beam", "modal", "update", "_update_objectives", "report", "commands", "acquire", "simulate", "cli")


def _module_name(path: Path, root: Path) -> str:
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def _modules(root: Path) -> dict[str, Path]:
    return {_module_name(p, root): p for p in sorted(root.rglob("*.py")) if "__pycache__" not in p.parts}


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """ids of the nodes inside ``if TYPE_CHECKING:`` blocks."""
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If):
            t = node.test
            name = t.id if isinstance(t, ast.Name) else t.attr if isinstance(t, ast.Attribute) else None
            if name == "TYPE_CHECKING":
                for child in node.body:
                    skip.update(id(n) for n in ast.walk(child))
    return skip


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """ematk modules imported by module ``name`` (anywhere in the file)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    skip = _type_checking_nodes(tree)
    package = name if _is_package(path) else name.rpartition(".")[0]
    out: set[str] = set()

    def resolve(target: str) -> str | None:
        # the longest prefix of target that is a module of ematk
        parts = target.split(".")
        while parts:
            cand = ".".join(parts)
            if cand in modules:
                return cand
            parts.pop()
        return None

    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == "ematk" or alias.name.startswith("ematk."):
                    m = resolve(alias.name)
                    if m:
                        out.add(m)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base_parts = package.split(".")
                if node.level > 1:
                    base_parts = base_parts[: len(base_parts) - (node.level - 1)]
                base = ".".join(base_parts)
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
                if not (target == "ematk" or target.startswith("ematk.")):
                    continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                m = sub if sub in modules else resolve(target)
                if m:
                    out.add(m)
    out.discard(name)
    return out


def _graph(root: Path = ROOT) -> dict[str, set[str]]:
    modules = _modules(root)
    return {name: _imports(name, path, modules) for name, path in modules.items()}


def _allowed_graph() -> dict[str, set[str]]:
    return {a: {b for b in bs if (a, b) not in KNOWN_EDGES} for a, bs in _graph().items()}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        # iterative Tarjan: (node, iterator over successors)
        work = [(v, iter(sorted(graph.get(v, ()))))]
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        while work:
            node, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                    break
                if w in on:
                    low[node] = min(low[node], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == node:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def _in(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


# --------------------------------------------------------------------------- the checker itself
def test_checker_sees_lazy_relative_and_absolute_imports(tmp_path):
    pkg = tmp_path / "ematk"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from .sub import b\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("import ematk.c\n")
    (pkg / "c.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .sub import b\n"
        "class K:\n    def m(self):\n        from . import a\n"
    )
    g = _graph(pkg)
    assert g["ematk.a"] == {"ematk.sub.b"}
    assert g["ematk.sub.b"] == {"ematk.c"}
    assert g["ematk.c"] == {"ematk.a"}  # the TYPE_CHECKING import is not an edge
    assert _cycles(g) == [["ematk.a", "ematk.c", "ematk.sub.b"]]


def test_checker_finds_modules():
    g = _graph()
    assert "ematk.frf" in g and "ematk.modal" in g and "ematk.modal.table" in g
    assert "ematk.frf" in g["ematk.modal.table"]


# --------------------------------------------------------------------------- the rules
def test_known_edges_still_exist():
    g = _graph()
    gone = sorted(e for e in KNOWN_EDGES if e[1] not in g.get(e[0], set()))
    assert not gone, f"remove these edges from KNOWN_EDGES, they are gone: {gone}"


def test_no_import_cycles():
    cycles = _cycles(_allowed_graph())
    assert not cycles, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in cycles)


def test_report_never_imports_commands():
    bad = sorted((a, b) for a, bs in _allowed_graph().items() if _in(a, "ematk.report")
                 for b in bs if _in(b, "ematk.commands"))
    assert not bad, bad


def test_io_imports_nothing_above_it():
    above = tuple(f"ematk.{p}" for p in ABOVE_IO)
    bad = sorted((a, b) for a, bs in _allowed_graph().items() if _in(a, "ematk.io")
                 for b in bs if any(_in(b, p) for p in above))
    assert not bad, bad


def test_modal_imports_no_acquisition_model_or_report_code():
    above = ("ematk.acquire", "ematk.simulate", "ematk.beam", "ematk.update", "ematk.report", "ematk.commands")
    bad = sorted((a, b) for a, bs in _allowed_graph().items() if _in(a, "ematk.modal")
                 for b in bs if any(_in(b, p) for p in above))
    assert not bad, bad


def test_the_window_module_is_low_level():
    # ematk.windows is shared by acquire, simulate, modal, the models and io: it may only use errors
    assert _graph()["ematk.windows"] <= {"ematk.errors"}


def test_only_the_cli_imports_commands():
    bad = sorted((a, b) for a, bs in _allowed_graph().items()
                 if not (_in(a, "ematk.commands") or a == "ematk.cli")
                 for b in bs if _in(b, "ematk.commands"))
    assert not bad, bad


def test_update_path_imports_heavy_modules_lazily():
    # `ematk update` pays for every module it imports (speed, issue 14 item 8): the CLI and the
    # identification modules import no estimator package (ematk.modal), plotting, scipy.signal
    # (1 s), numba or lmfit at import; the line selection and a model FRF load neither
    # scipy.signal nor ematk.modal nor matplotlib (numba comes with the first block solve).
    import subprocess
    import sys

    code = (
        "import sys\n"
        "import ematk.cli, ematk.commands.update, ematk.campaign.identify, ematk.update.identification\n"
        "import ematk.update.isolator as iso\n"
        "heavy = ['scipy.signal', 'ematk.modal', 'matplotlib', 'numba', 'lmfit', 'pandas']\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
        "import numpy as np\n"
        "f = np.linspace(1.0, 2000.0, 4000)\n"
        "h = (1.0 / (300.0**2 - f**2 + 30j * f))[:, None, None]\n"
        "assert iso.select_lines(f, h, 600).sum() < 4000\n"
        "b = iso.IsolatorBuilder(law='fractional')\n"
        "v = dict(kbar=30.0, d=1.5, tau=1e-3, alpha=0.5, R=5.0, x1=b.x_supports[0], x2=b.x_supports[1])\n"
        "assert np.all(np.isfinite(b(v, f[:100])))\n"
        "print(sorted(m for m in heavy[:3] if m in sys.modules))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.split("\n")[:2] == ["[]", "[]"], r.stdout + r.stderr


def test_no_module_over_1000_lines():
    """Issue 12: one job per file; a module that grows past 1000 lines is split, not extended."""
    sizes = {str(p.relative_to(ROOT.parent)): len(p.read_text(encoding="utf-8").splitlines())
             for p in ROOT.rglob("*.py")}
    assert len(sizes) > 100  # the walk found the package
    big = {k: v for k, v in sizes.items() if v > 1000}
    assert not big, big
