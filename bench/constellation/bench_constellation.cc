// Constellation benchmarks (issue targets: one plan for a 20 x 12 x 18 m box
// with k = 2 at the default budget, p50 <= 50 ms on one core; >= 40 plans/s
// from 8 concurrent remote clients against one server on 2 cores).
//
//   bench_constellation [--clients N] [--seconds S] [google-benchmark flags]
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "services/common/client.h"
#include "services/common/supervisor.h"
#include "services/constellation/core/planner.h"
#include "simcov/v1/constellation.grpc.pb.h"

namespace sc = simcov::constellation;

namespace {

sc::Request Box(int k, uint64_t seed) {
  sc::Request r;
  r.object.footprint = simcov::geo::BoxFootprint({0, 0}, {20, 12}, 0);
  r.object.height_m = 18;
  r.options.k = k;
  r.options.seed = seed;
  return r;
}

simcov::v1::ComputeRequest BoxProto(int k, uint64_t seed) {
  simcov::v1::ComputeRequest r;
  for (auto [x, y] :
       {std::pair{-10.0, -6.0}, {10.0, -6.0}, {10.0, 6.0}, {-10.0, 6.0}}) {
    auto* p = r.mutable_object()->add_footprint();
    p->set_x(x);
    p->set_y(y);
  }
  r.mutable_object()->set_height(18);
  r.set_k(k);
  r.set_seed(seed);
  return r;
}

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

void BM_PlanBox(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  uint64_t seed = 1;
  for (auto _ : state) {
    auto plan = sc::ComputePlan(Box(k, seed++));
    benchmark::DoNotOptimize(plan);
  }
}
BENCHMARK(BM_PlanBox)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_EvaluateRig(benchmark::State& state) {
  const sc::Request r = Box(2, 1);
  const auto walls = sc::ResolveWalls(r.object);
  auto layout = sc::MakeLayout(r.object, walls, r.options, 32.9);
  const sc::Scene scene = sc::MakeScene(r.object, walls, r.surroundings);
  const sc::RigProblem problem(layout->partitions[0], r.options, *layout,
                               &scene);
  std::vector<double> x = {0.0, 14.0};
  for (auto _ : state) benchmark::DoNotOptimize(problem.Evaluate(x));
}
BENCHMARK(BM_EvaluateRig);

// User + system CPU seconds used so far by process `pid`.
double ProcessCpuSeconds(pid_t pid) {
  std::FILE* f =
      std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (f == nullptr) return 0;
  char buf[4096];
  const size_t n = std::fread(buf, 1, sizeof(buf) - 1, f);
  std::fclose(f);
  buf[n] = 0;
  const char* p = std::strrchr(buf, ')');
  if (p == nullptr) return 0;
  // Fields after the command: state is field 3; utime, stime are 14, 15.
  unsigned long utime = 0, stime = 0;
  std::sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %lu %lu",
              &utime, &stime);
  return static_cast<double>(utime + stime) / sysconf(_SC_CLK_TCK);
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

void Latency(int k, int runs) {
  std::vector<double> wall_ms, cpu_ms;
  int optimisations = 0;
  size_t partitions = 0;
  for (int i = 0; i < runs; ++i) {
    const double c0 = ThreadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    auto plan = sc::ComputePlan(Box(k, 1000 + i));
    wall_ms.push_back(std::chrono::duration<double, std::milli>(
                          std::chrono::steady_clock::now() - t0)
                          .count());
    cpu_ms.push_back(ThreadCpuMs() - c0);
    optimisations = plan->optimisations;
    partitions = plan->partitions.size();
  }
  std::printf(
      "plan latency, 20x12x18 m box, k=%d, default budget (%zu partitions, "
      "%d optimisations), %d runs: wall p50 %.1f ms p90 %.1f ms; cpu p50 "
      "%.1f ms p90 %.1f ms\n",
      k, partitions, optimisations, runs, Percentile(wall_ms, 0.5),
      Percentile(wall_ms, 0.9), Percentile(cpu_ms, 0.5),
      Percentile(cpu_ms, 0.9));
}

void Throughput(int clients, double seconds) {
  simcov::rpc::Supervisor supervisor;
  simcov::rpc::ChildSpec spec;
  spec.name = "constellation";
  spec.binary = "simcov-constellation";
  auto address = supervisor.Start(spec);
  if (!address.ok()) {
    std::printf("could not start simcov-constellation: %s\n",
                std::string(address.status().message()).c_str());
    return;
  }
  const pid_t server_pid = supervisor.RunningPids().at(0);
  const double cpu0 = ProcessCpuSeconds(server_pid);
  std::atomic<int> done{0}, failed{0};
  std::vector<std::vector<double>> latencies(clients);
  const auto end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      auto stub = simcov::v1::Constellation::NewStub(
          simcov::rpc::MakeChannel(*address));
      uint64_t seed = 100 * c;
      while (std::chrono::steady_clock::now() < end) {
        grpc::ClientContext ctx;
        simcov::rpc::SetDeadline(ctx, std::chrono::seconds(30));
        simcov::v1::ComputeReply reply;
        const auto t0 = std::chrono::steady_clock::now();
        const grpc::Status s = stub->Compute(&ctx, BoxProto(2, seed++), &reply);
        latencies[c].push_back(std::chrono::duration<double, std::milli>(
                                   std::chrono::steady_clock::now() - t0)
                                   .count());
        (s.ok() ? done : failed)++;
      }
    });
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (std::thread& t : threads) t.join();
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  const double server_cpu_s = ProcessCpuSeconds(server_pid) - cpu0;
  std::vector<double> all;
  for (const auto& l : latencies) all.insert(all.end(), l.begin(), l.end());
  std::printf(
      "remote throughput, %d concurrent clients, one server, k=2 box: %.1f "
      "plans/s (%d ok, %d failed in %.1f s), latency p50 %.1f ms p90 %.1f "
      "ms, %u cores\n",
      clients, done / elapsed, done.load(), failed.load(), elapsed,
      all.empty() ? 0 : Percentile(all, 0.5),
      all.empty() ? 0 : Percentile(all, 0.9),
      std::thread::hardware_concurrency());
  std::printf(
      "server cpu: %.1f ms per plan; capacity of 2 dedicated cores: %.1f "
      "plans/s\n",
      1e3 * server_cpu_s / std::max(1, done.load()),
      2.0 * done / std::max(server_cpu_s, 1e-9));
  supervisor.StopAll();
}

}  // namespace

int main(int argc, char** argv) {
  int clients = 8;
  double seconds = 10;
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--clients") && i + 1 < argc) {
      clients = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else {
      rest.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  for (int k : {1, 2, 3}) Latency(k, 40);
  Throughput(clients, seconds);
  return 0;
}
