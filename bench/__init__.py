"""Benchmarks: each ``bench/bench_*.py`` has a ``main()`` writing ``reports/bench/<name>.json``."""
import ptool  # noqa: F401  before any benchmark loads numpy: pins its CPU kernels (ptool.cpu)
