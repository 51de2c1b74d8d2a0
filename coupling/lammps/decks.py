"""Find cavein's LAMMPS input decks and run one with its variables set from Python.

The decks live in the repository's top-level ``lammps_inputs/``; an installed cavein
carries a copy inside the package (``cavein/coupling/lammps_inputs``), put there by CMake.
"""
from __future__ import annotations

import pathlib
from collections.abc import Mapping

import cavein.coupling


def deck_folder() -> pathlib.Path:
    """The folder holding the decks (installed copy first, then the source tree)."""
    for folder in cavein.coupling.__path__:
        candidate = pathlib.Path(folder) / "lammps_inputs"
        if candidate.is_dir():
            return candidate.resolve()
    source = pathlib.Path(__file__).resolve().parents[2] / "lammps_inputs"
    if source.is_dir():
        return source
    raise FileNotFoundError("cavein's lammps_inputs folder is missing: reinstall cavein")


def run_deck(lmp, name: str, variables: Mapping[str, object]) -> None:
    """Define ``variables`` as LAMMPS string variables (plus ``cavein_inputs``) and run deck ``name``."""
    folder = deck_folder()
    deck = folder / name
    if not deck.is_file():
        raise FileNotFoundError(f"no deck {name} in {folder}")
    for key, value in {"cavein_inputs": folder, **variables}.items():
        lmp.command(f'variable {key} string "{value}"')
    lmp.file(str(deck))
