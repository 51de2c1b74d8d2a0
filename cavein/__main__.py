"""``python -m cavein``: the ``cavein`` command line (:func:`cavein.coupling.cli.main`)."""
import sys

from cavein.coupling.cli import main

if __name__ == "__main__":
    sys.exit(main())
