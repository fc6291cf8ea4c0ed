"""`vfgrasp`: the command line. Each subcommand lives in `vfgrasp_bt/commands/<name>.py` with
`add_parser(subparsers)` and `run(args) -> int`; `vfgrasp bench NAME` runs
`vfgrasp_bt/bench/<name>.py:main(argv)`.

Exit codes: 0 ok, 1 the user's file is wrong, 2 a run (or a device, or the run record) failed.

Messages go through `logging`: progress (the `vfgrasp` logger at INFO) and warnings on stderr,
results on stdout. `-v` adds debug messages of this project's packages, `-q` keeps warnings only;
other libraries' loggers stay at WARNING either way.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import pkgutil
import sys

from vfgrasp_bt import __version__
from vfgrasp_bt.app import commands
from vfgrasp_bt.core.errors import DependencyNotInstalled, DeviceError, FileProblem, ParameterError, VfgraspError

EXIT_OK, EXIT_USER, EXIT_RUN = 0, 1, 2
OUR_LOGGERS = ("vfgrasp", "vfgrasp_bt", "behaviours", "drivers")


class _Stderr(logging.Handler):
    """Writes to the current `sys.stderr` (looked up per message, so a redirected stream is used);
    progress lines bare, other messages with their level."""

    def emit(self, record: logging.LogRecord) -> None:
        text = record.getMessage()
        if record.levelno != logging.INFO:
            text = f"{record.levelname.lower()}: {text}"
        try:
            print(text, file=sys.stderr, flush=True)
        except (OSError, ValueError):  # a closed pipe (`| head`) must not stop the cell
            pass


def configure_logging(verbose: bool, quiet: bool) -> None:
    """Progress (the `vfgrasp` logger at INFO) unless -q; debug messages of this project's
    packages with -v; the rest (pydot, matplotlib, ...) at WARNING."""
    root = logging.getLogger()
    for h in [h for h in root.handlers if isinstance(h, _Stderr)]:
        root.removeHandler(h)
    root.addHandler(_Stderr())
    root.setLevel(logging.WARNING)
    for name in OUR_LOGGERS:
        logging.getLogger(name).setLevel(logging.DEBUG if verbose else logging.WARNING)
    logging.getLogger("vfgrasp").setLevel(logging.DEBUG if verbose else logging.WARNING if quiet else logging.INFO)


class _Parser(argparse.ArgumentParser):
    """Usage mistakes are the user's: exit 1, not argparse's 2 (which means a run failed here)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(EXIT_USER, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="vfgrasp", description="Behaviour-tree grasp cells for food products.")
    parser.add_argument("--version", action="version", version=f"vfgrasp-bt {__version__}")
    level = parser.add_mutually_exclusive_group()
    level.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    level.add_argument("-q", "--quiet", action="store_true", dest="quiet_log",
                       help="warnings and results only (no progress)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    configure_logging(args.verbose, args.quiet_log)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USER
    try:
        return int(args.func(args) or 0)
    except FileProblem as e:
        for p in e.problems:
            print(f"error: {p}", file=sys.stderr)
        return EXIT_USER
    except ParameterError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_USER
    except DependencyNotInstalled as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_RUN
    except DeviceError as e:
        print(f"device error: {e}", file=sys.stderr)
        return EXIT_RUN
    except VfgraspError as e:  # the run record or the live view: not the user's file
        print(f"error: {e}", file=sys.stderr)
        return EXIT_RUN
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_RUN
    except BrokenPipeError:
        # the reader went away (`vfgrasp explain R | head`): not an error of ours; keep the
        # interpreter from complaining again when it flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
