"""The Python package's tests (a package, so that mypy tells its conftest from derive's)."""
