"""The strata model: a 2D bonded disk soil around a rigid tunnel wall, on LAMMPS."""
