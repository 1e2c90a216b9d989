"""Benchmark modules, one per topic; each defines ``run() -> list[repro.bench.BenchRow]``."""
