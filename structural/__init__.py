"""cavein's structural part: a nonlinear segmental ring driven to collapse by earth pressure."""
