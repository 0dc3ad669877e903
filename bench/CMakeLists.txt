# Benchmarks: run on demand (bench/run), never as timed unit tests.
