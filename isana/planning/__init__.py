"""Inflated grid, exact A*, cognitive waypoints, multi-floor routes and re-planning (pure)."""
