"""dexter_control package."""
