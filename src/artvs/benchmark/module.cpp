// Module benchmark.
