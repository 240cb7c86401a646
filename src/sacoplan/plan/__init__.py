"""Plan files (RULINGS §8): the one vocabulary of planners, the solver, the validator and users."""
