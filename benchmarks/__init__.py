"""Benchmarks: scripts that measure speed and quality and print tables (``python -m benchmarks.NAME``)."""
