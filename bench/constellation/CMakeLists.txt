# Constellation benchmarks: plan latency on one core and plans per second
# with concurrent remote clients.
simcov_add_bench(bench_constellation SOURCES bench_constellation.cc
                 LIBS simcov::constellation_core simcov::constellation_rpc
                      simcov::rpc_client)
add_dependencies(bench_constellation simcov-constellation)
