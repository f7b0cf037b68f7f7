"""The ``bugnav`` command, from Python: the same program as the Rust binary, with Python
controllers (``py:module:Class`` names in study files) available.

``python -m bugnav sweep study.toml --out results`` or, after ``pip install .``, plain
``bugnav sweep ...``.
"""

import os
import sys


def main() -> None:
    """Runs the command on ``sys.argv`` and exits with its status."""
    # As `python -m` does: modules named by py:module:Class resolve from the current folder.
    if os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    from . import _native

    sys.stdout.flush()
    sys.exit(_native.cli(["bugnav", *sys.argv[1:]]))


if __name__ == "__main__":
    main()
