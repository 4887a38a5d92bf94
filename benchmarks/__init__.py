"""Benchmarks: the grasp benchmark (``handlegrasp bench``: corpora, planners, runner, report,
gates) and scripts that measure speed and quality (``python -m benchmarks.NAME``)."""
