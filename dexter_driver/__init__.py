"""dexter_driver package."""
