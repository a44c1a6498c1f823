"""Tiny nodes for the launcher's tests (started as ``python -m pmtest_nodes.<name>``)."""
