"""The one way a bench script hands over its report: JSON on stdout (read by ``bench/run``),
and the same text in ``--out`` when given."""
from __future__ import annotations

import json
import pathlib


def emit(report: dict, out: pathlib.Path | None) -> None:
    """Print ``report`` as indented JSON; also write it to ``out`` unless that is None."""
    text = json.dumps(report, indent=2)
    print(text)
    if out:
        pathlib.Path(out).write_text(text + "\n")
