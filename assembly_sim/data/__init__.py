"""Package data: the bundled scenarios and goldens (mapped in pyproject.toml)."""
