"""The ``isana`` command line.

Each subcommand lives in its own module under :mod:`isana.commands` and registers itself
through ``register(subparsers)``. Those modules import only the standard library at top
level, so ``isana --help`` stays fast; heavy imports happen inside their ``run`` functions.

Exit status: 0 success, 2 bad input or usage (one line on stderr), 1 internal error.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings
from collections.abc import Sequence

from isana.errors import IsanaError

__all__ = ["COMMAND_MODULES", "IsanaArgumentParser", "main"]

#: subcommand name -> module that registers it (kept in CONTRACT.md order).
COMMAND_MODULES: dict[str, str] = {
    "tui": "isana.commands.tui",
    "demo": "isana.commands.demo",
    "map": "isana.commands.map",
    "align": "isana.commands.align",
    "localize": "isana.commands.localize",
    "detect": "isana.commands.detect",
    "track": "isana.commands.track",
    "plan": "isana.commands.plan",
    "speak": "isana.commands.speak",
    "asr": "isana.commands.asr",
    "replay": "isana.commands.replay",
    "sim": "isana.commands.sim",
    "import": "isana.commands.import_",
    "record": "isana.commands.record",
    "review": "isana.commands.review",
}

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2


class _UsageExit(Exception):
    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


class IsanaArgumentParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors become one line on stderr and exit 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageExit(f"{self.prog}: {message} (see '{self.prog} --help')")


def build_parser() -> IsanaArgumentParser:
    """The full parser with every available subcommand registered."""
    parser = IsanaArgumentParser(
        prog="isana",
        description=(
            "ISANA console: rehearse and walk indoor routes by voice and keys. "
            "Without a subcommand, opens the trainer on the demo building."
        ),
    )
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=IsanaArgumentParser)
    for module_name in COMMAND_MODULES.values():
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as err:
            if err.name != module_name:
                raise
            continue  # a subcommand whose module is not part of this build
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    The one error boundary of every entry point: a known error is one line and exit 2, anything
    else one line and exit 1 (the traceback only under ``ISANA_DEBUG=1``). Warnings raised by
    third-party code (scipy, OpenCV, matplotlib, ...) while the command runs are caught and said
    in that one line, or as one ``isana: warning:`` line each when the command succeeds.
    """
    args_list = list(sys.argv[1:] if argv is None else argv)
    if not args_list or (args_list[0] not in COMMAND_MODULES
                         and args_list[0] not in ("-h", "--help", "--version")):
        args_list = ["tui", *args_list]  # `isana [tui options]` is `isana tui [...]`
    os.environ.setdefault("OPENCV_LOG_LEVEL", "ERROR")  # OpenCV's own WARN lines on stderr
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        code, message = _run(args_list)
    notes = _third_party(caught)
    if message is not None:
        print(message + (f" (warnings: {'; '.join(notes)})" if notes else ""), file=sys.stderr)
    else:
        for note in notes:
            print(f"isana: warning: {note}", file=sys.stderr)
    return code


def _third_party(caught: list[warnings.WarningMessage]) -> list[str]:
    """Third-party warnings as short texts; ISANA's own are shown again as they were."""
    notes: list[str] = []
    for w in caught:
        filename = str(w.filename)
        if ("/isana/" in filename or "/isana_tui/" in filename) and "site-packages" not in filename:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
            continue
        text = f"{w.category.__name__}: {_one_line(str(w.message))}"
        if text not in notes:
            notes.append(text)
    return notes[:5]


def _run(args_list: list[str]) -> tuple[int, str | None]:
    """(exit status, the one stderr line to print or None)."""
    try:
        parser = build_parser()
        args = parser.parse_args(args_list)
        if args.version:
            from isana import __version__

            print(__version__)
            return EXIT_OK, None
        return int(args.func(args) or 0), None
    except _UsageExit as err:
        return EXIT_BAD_INPUT, _one_line(err.message)
    except IsanaError as err:
        return EXIT_BAD_INPUT, f"isana: {_one_line(str(err))}"
    except KeyboardInterrupt:
        return 130, "isana: interrupted"
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_OK, None
    except SystemExit as err:  # argparse --help and friends
        code = err.code
        return (code if isinstance(code, int) else (0 if code is None else EXIT_BAD_INPUT)), None
    except Exception as err:  # noqa: BLE001 - last resort: a traceback is a bug, say so in one line
        if os.environ.get("ISANA_DEBUG", "0") not in ("", "0"):
            import traceback

            traceback.print_exc()
        return EXIT_INTERNAL, (
            f"isana: internal error: {type(err).__name__}: {_one_line(str(err))[:500]} "
            "(this is a bug; rerun with ISANA_DEBUG=1 for the traceback)")


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _silence_stdout() -> None:
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except OSError:
        pass


def entry_point() -> None:
    """Console-script entry: exit with :func:`main`'s status."""
    sys.exit(main())
