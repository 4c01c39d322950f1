# World benchmarks: ray casting, depth frames, lockstep ticks.
simcov_add_bench(bench_world SOURCES world_bench.cc LIBS simcov::world)
target_compile_definitions(bench_world PRIVATE SIMCOV_SOURCE_DIR="${SIMCOV_SOURCE_DIR}")
