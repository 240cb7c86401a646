"""Re-planning from the live state (``sacoplan replan``, docs/replan.md): the horizon cut at an
instant, the current state judged, a committed plan carried on from there."""
