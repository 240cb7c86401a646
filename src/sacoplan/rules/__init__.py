"""The flight rules (RULINGS §3–5) in one place, used by the optimizer, solver and validator."""
