"""Validation cases: registry, checks and the report writer (``fvkfem validate``)."""
