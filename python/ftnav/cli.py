"""The ``ftnav`` command installed with the package: the command line of the ``ftnav``
binary (``bench``, ``eval``, ``train``, ``reproduce``, ``export``, ``replay``), run
in-process by the native module."""

from __future__ import annotations

import sys
from typing import Optional, Sequence

from . import _ftnav


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs ``ftnav`` with ``argv`` (default: ``sys.argv[1:]``) and returns its exit code
    (0 success, 1 failure, 2 bad input, 130 interrupted)."""
    args = list(sys.argv[1:] if argv is None else argv)
    for a in args:
        if not isinstance(a, str):
            raise TypeError(f"argv: expected strings, got {a!r}")
    sys.stdout.flush()
    sys.stderr.flush()
    return int(_ftnav.run_cli(["ftnav", *args]))


if __name__ == "__main__":
    sys.exit(main())
