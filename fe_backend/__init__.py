"""fe_backend package."""
