"""``python -m tdsim``: the command line, for environments where the entry point is not on PATH."""

from tdsim.cli import main

main()
