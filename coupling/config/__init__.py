"""What a run is asked to do, read from TOML: the run, strata, study and moment settings and
the timestep formulas the checks need (the TOML reader they share is :mod:`cavein.structural.tomlio`)."""
