"""``python -m cavein``: the ``cavein`` command line (:func:`coupling.cli.main`)."""
import sys

from coupling.cli import main

if __name__ == "__main__":
    sys.exit(main())
