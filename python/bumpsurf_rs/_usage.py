"""argparse for the subcommands Python implements (``study``, ``plot``, ``import
commonroad``), its usage errors on one line as the core's (exit 2, one line on stderr,
docs/studies.md): argparse itself prints the usage and the error on two."""

from __future__ import annotations

import argparse
import sys
from typing import NoReturn

__all__ = ["OneLineParser"]


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose usage error is one line on stderr, then exit 2."""

    def error(self, message: str) -> NoReturn:
        line = " ".join(f"{self.prog}: {message} (see {self.prog} --help)".split())
        print(line, file=sys.stderr)
        sys.exit(2)
