"""Run a check script on one and on two MPI ranks (for the tests that compare them)."""
from __future__ import annotations

import json
import pathlib
import shutil
import subprocess
import sys


def results_on_1_and_2_ranks(script: pathlib.Path, workdir: pathlib.Path, timeout: float = 600) -> dict:
    """Run ``script WORKDIR OUT.json`` under ``mpiexec -n 1`` and ``-n 2``; their JSON by rank count."""
    mpiexec = shutil.which("mpiexec", path=str(pathlib.Path(sys.executable).parent))
    assert mpiexec, "mpiexec from the mpich wheel is missing"
    results = {}
    for ranks in (1, 2):
        out = workdir / f"ranks{ranks}.json"
        run = subprocess.run([mpiexec, "-n", str(ranks), sys.executable, str(script), str(workdir), str(out)],
                             capture_output=True, text=True, timeout=timeout)
        assert run.returncode == 0, run.stdout + run.stderr
        results[ranks] = json.loads(out.read_text())
    return results
