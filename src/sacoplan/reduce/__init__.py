"""Per-table reductions (worst row / column / table colours) and their content-keyed cache."""
