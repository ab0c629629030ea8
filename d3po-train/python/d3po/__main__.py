"""``python -m d3po ARGS``: the ``d3po-train`` command line, in-process."""

import sys

from d3po import _native


def entry() -> None:
    """Console-script entry point (``d3po ARGS``)."""
    sys.exit(_native.main(["d3po", *sys.argv[1:]]))


if __name__ == "__main__":
    entry()
