"""Helpers shared by the test suites (processes, topics, waiting)."""
