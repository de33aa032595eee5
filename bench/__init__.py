"""Benchmarks: each ``bench/bench_*.py`` has a ``main()`` writing ``reports/bench/<name>.json``."""
