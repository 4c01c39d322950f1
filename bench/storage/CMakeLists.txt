# Storage benchmarks against a real PostgreSQL the binary starts itself.
simcov_add_bench(bench_storage SOURCES bench_storage.cc
                 LIBS simcov::storage simcov::storage_testing)
