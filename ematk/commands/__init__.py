"""Subcommands of the ``ematk`` CLI, one module each (see :mod:`ematk.cli`)."""
