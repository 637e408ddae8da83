"""Command-line interface: ``ematk <command> ...``.

Each subcommand lives in its own module ``ematk.commands.<name>`` that
defines ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``.
Modules are imported only when their command runs, so ``ematk --help`` is fast
and a broken optional dependency of one command cannot break the others.

Errors that ematk raises deliberately (:class:`ematk.errors.EmatkError`) are
printed as one line on stderr without a traceback, and the exit code is 2.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.util
import os
import sys
import warnings
from collections.abc import Sequence

from . import __version__
from .errors import EmatkError

__all__ = ["main", "build_parser", "COMMANDS"]

#: Subcommand name -> (module, one-line help used before the module is imported).
COMMANDS: dict[str, str] = {
    "info": "list the datasets of a lab file (UFF, CSV, MAT, HDF5)",
    "modes": "complex modes of the coupled beam model (Table 2 style)",
    "fit": "estimate modal parameters from measured FRFs",
    "frf": "averaged FRFs and coherence from raw hammer/accelerometer records",
    "simulate": "virtual hammer test of the paper's Fig. 4 set-up",
    "update": "identify support stiffness, stiffness ratio and loss factor",
    "report": "test-versus-model comparison report (HTML, optional PDF)",
    "batch": "identify many test files in parallel (dask.distributed), resumable, with a campaign report",
}


def _available() -> dict[str, str]:
    out = {}
    for name, help_text in COMMANDS.items():
        spec = importlib.util.find_spec(f"ematk.commands.{name}")
        if spec is not None:
            out[name] = help_text
    return out


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line on stderr (exit 2), like ematk's own errors."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser(load: str | None = None) -> argparse.ArgumentParser:
    """Build the argument parser.

    Parameters
    ----------
    load : str, optional
        Name of the one subcommand whose module is imported to add its
        arguments (all others get a placeholder parser).
    """
    parser = _Parser(
        prog="ematk",
        description="Experimental modal analysis and model updating toolkit.",
    )
    parser.add_argument("--version", action="version", version=f"ematk {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, help_text in _available().items():
        if name == load:
            module = importlib.import_module(f"ematk.commands.{name}")
            p = sub.add_parser(name, help=getattr(module, "HELP", help_text),
                               description=getattr(module, "HELP", help_text))
            module.add_arguments(p)
            p.set_defaults(_run=module.run)
        else:
            sub.add_parser(name, help=help_text, add_help=False)
    return parser


@contextlib.contextmanager
def _tidy_warnings():
    """Warnings of a command as one ``note:`` line each on stderr, each message once, control characters escaped.

    Python's own format (file, line, source) is for developers; a lab engineer reads the message. Warnings that
    a command records itself (``warnings.catch_warnings``) are not affected.
    """
    from .commands.info import printable

    seen: set[str] = set()
    previous = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):  # noqa: ARG001 - warnings' signature
        text = printable(str(message))
        if text not in seen:
            seen.add(text)
            print(f"note: {text}", file=sys.stderr)

    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = previous


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 success, 2 input error)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    name = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(load=name if name in _available() else None)
    try:
        args = parser.parse_args(argv)
        if getattr(args, "_run", None) is None:
            # no subcommand: usage on stderr, exit 2 (as for any usage error)
            parser.print_help(sys.stderr)
            return 2
        with _tidy_warnings():
            return int(args._run(args) or 0)
    except EmatkError as exc:
        print(f"ematk {name}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # e.g. `ematk info FILE --json | head`: the reader left; not an error of ours
        try:  # keep Python's exit-time flush of stdout from raising again
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 0
    except KeyboardInterrupt:
        print("ematk: interrupted", file=sys.stderr)
        return 130


def console_main() -> None:
    """The ``ematk`` console script: :func:`main`, then the process ends without Python's teardown.

    The interpreter's finalisation (collecting every module, numba's and LLVM's objects) took
    0.2-0.3 s of every command (measured: start + exit 0.23-0.28 s against 0.05 s this way).  The
    outputs are already closed (atomic writes); the standard streams are flushed and the ``atexit``
    handlers run (logging, dask, multiprocessing), then ``os._exit``.  With another Python thread
    still alive (its work would be cut off) the normal exit is kept.
    """
    code = main()
    import threading

    if threading.active_count() != 1:
        sys.exit(code)
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a reader that left (BrokenPipeError), a closed stream
            pass
    import atexit

    atexit._run_exitfuncs()
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    console_main()
