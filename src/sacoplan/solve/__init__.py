"""The built-in solver: candidates per configuration, dynamic programming over the horizon,
and an exact schedule of turns and mode changes."""
