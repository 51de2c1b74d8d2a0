"""The strata decks run as plain LAMMPS input, with `lmp -in ... -var ...` and no driver."""
from __future__ import annotations

import pathlib
import subprocess
import sys

from cavein.coupling.lammps.decks import deck_folder
from cavein.coupling.lammps.data_files import write_disk_data
from cavein.coupling.lammps.plugin import plugin_path
from cavein.coupling.config.run import load_run_config
from cavein.coupling.strata.bed import model_variables
from cavein.coupling.strata.packing import loose_cloud

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def lmp(deck: str, variables: dict, cwd: pathlib.Path) -> subprocess.CompletedProcess:
    command = [str(pathlib.Path(sys.executable).parent / "lmp"), "-log", str(cwd / f"{deck}.log"),
               "-in", str(deck_folder() / deck), "-var", "cavein_plugin", str(plugin_path()),
               "-var", "cavein_inputs", str(deck_folder())]
    for key, value in variables.items():
        command += ["-var", key, str(value)]
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=300)


def test_pack_and_bond_decks_run_with_plain_lmp(tmp_path):
    strata = load_run_config(EXAMPLES / "tiny.toml").strata
    cloud = loose_cloud(strata)
    write_disk_data(tmp_path / "loose.data", cloud.x, cloud.y, cloud.diameter * cloud.scale,
                    (0.0, strata.domain.width, 0.0, strata.domain.height))
    shared = {k: v for k, v in model_variables(strata).items()}
    pack = lmp("strata_pack.in", dict(shared, data=tmp_path / "loose.data", scale=cloud.scale,
                                      expand_steps=300, relax_steps=100, settle_steps=200, settle_speed=1e-3,
                                      checkpoint_steps=100, checkpoint_a=tmp_path / "level.checkpoint.a",
                                      checkpoint_b=tmp_path / "level.checkpoint.b",
                                      out_restart=tmp_path / "level.restart", out_data=tmp_path / "level.data"),
               tmp_path)
    assert pack.returncode == 0, pack.stdout[-2000:] + pack.stderr
    assert (tmp_path / "level.data").is_file() and (tmp_path / "level.restart").is_file()
    # The tunnel cut and the rest after it run in one instance (the floor servo, which runs
    # between them from Python, is left out: the floor stays where it is).
    both = tmp_path / "tunnel_and_rest.in"
    both.write_text(f"include {deck_folder() / 'strata_tunnel.in'}\ninclude {deck_folder() / 'strata_tunnel_rest.in'}\n")
    tunnel = lmp(both, dict(shared, level=tmp_path / "level.restart", r_min=strata.particles.d_min / 2,
                            density=strata.particles.density, settle_steps=200, settle_speed=1e-3,
                            out_restart=tmp_path / "bed.restart", out_data=tmp_path / "bed.data"), tmp_path)
    assert tunnel.returncode == 0, tunnel.stdout[-2000:] + tunnel.stderr
    assert "tunnel cut:" in tunnel.stdout and (tmp_path / "bed.data").is_file()
    # Stage 2: the bonding, the rest (which cavein runs from Python, here one run) and its end.
    stage2 = tmp_path / "bond_and_rest.in"
    stage2.write_text(f"include {deck_folder() / 'strata_bond.in'}\ninclude {deck_folder() / 'strata_rest.in'}\n"
                      f"run 200\ninclude {deck_folder() / 'strata_rest_end.in'}\n")
    bond = lmp(stage2, dict(shared, bed=tmp_path / "bed.data", bed_format="data", bonding="yes",
                            gap_tolerance=0.1, tensile_strength=36, shear_strength=36, bond_area=0,
                            static_gamma=100, settle_speed=1e-4, halt_every=1000, out_restart=tmp_path / "at_rest.restart"), tmp_path)
    assert bond.returncode == 0, bond.stdout[-2000:] + bond.stderr
    assert (tmp_path / "at_rest.restart").is_file()
    assert "bond/contacts" in (tmp_path / "bond_and_rest.in.log").read_text()
