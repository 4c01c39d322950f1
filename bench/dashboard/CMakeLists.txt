simcov_add_bench(bench_dashboard SOURCES bench_dashboard.cc
                 LIBS simcov::dashboard simcov::dashboard_testing
                      simcov::storage simcov::storage_testing CLI11::CLI11
                      Threads::Threads PkgConfig::SIMCOV_HTTPLIB)
