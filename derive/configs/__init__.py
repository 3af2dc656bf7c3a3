"""Configuration files (TOML) and their published reference data; not code."""
