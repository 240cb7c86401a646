"""The instance model: events, thrusters, configurations, table headers and applicability."""
