"""The MuJoCo backend (the default)."""
