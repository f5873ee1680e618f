"""dexter_planner package."""
