// Storage benchmarks on a private PostgreSQL cluster (durable, fsync on: the
// embedded default) in a temporary directory:
//   BM_SaveMission   one mission with trajectories: 8 drones, 600 s at 1 Hz
//   BM_GetMission    reading that mission back with all of its timelines
//   BM_ListMissions  `missions list` queries over 10 000 stored missions;
//                    p50/p95 latencies are printed as counters (ms)
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "benchmark/benchmark.h"
#include "storage/embedded_cluster.h"
#include "storage/pg_store.h"
#include "storage/testing/sample_mission.h"
#include "storage/testing/test_cluster.h"

namespace simcov::storage {
namespace {

using testing::MakeSampleMission;
using testing::SampleShape;

constexpr int kListedMissions = 10000;

struct Bench {
  std::string dir;
  std::unique_ptr<EmbeddedCluster> cluster;
  std::string conninfo;       // database for save/get
  std::string list_conninfo;  // database holding exactly the listed missions
  std::unique_ptr<PgStore> store;
  std::unique_ptr<PgStore> async_store;  // synchronous_commit = off
  std::unique_ptr<PgStore> list_store;
  int64_t full_mission_id = 0;
  double load_s = 0;  // wall seconds to store the 10 000 listed missions
};
Bench* bench = nullptr;

std::unique_ptr<PgStore> Connect(const std::string& conninfo) {
  PgStoreOptions options;
  options.conninfo = conninfo;
  absl::StatusOr<std::unique_ptr<PgStore>> store = PgStore::Connect(options);
  if (!store.ok()) {
    std::fprintf(stderr, "%s\n", store.status().ToString().c_str());
    std::exit(1);
  }
  return std::move(*store);
}

void Check(const absl::Status& s) {
  if (!s.ok()) {
    std::fprintf(stderr, "bench_storage: %s\n", s.ToString().c_str());
    std::exit(1);
  }
}

void SetUp() {
  bench = new Bench;
  char tmpl[] = "/tmp/simcov-pgbench-XXXXXX";
  if (mkdtemp(tmpl) == nullptr) std::exit(1);
  chmod(tmpl, 0755);
  bench->dir = tmpl;
  ClusterOptions options;
  options.var_dir = bench->dir;
  options.database = "simcov_bench";
  bench->cluster = std::make_unique<EmbeddedCluster>(options);
  Check(bench->cluster->Start());
  bench->conninfo = *bench->cluster->ConnInfo();
  Check(testing::ExecSql(bench->conninfo, "CREATE DATABASE simcov_list")
            .status());
  bench->list_conninfo = bench->conninfo + " dbname=simcov_list";
  bench->store = Connect(bench->conninfo);
  Check(bench->store->Migrate());
  bench->async_store =
      Connect(bench->conninfo + " options='-c synchronous_commit=off'");
  bench->list_store = Connect(bench->list_conninfo);
  Check(bench->list_store->Migrate());

  // The listed missions: every scenario/variant/k/m cell, ten studies.
  // Loaded with asynchronous commit to keep set-up short; it does not change
  // what the queries read.
  std::unique_ptr<PgStore> loader =
      Connect(bench->list_conninfo + " options='-c synchronous_commit=off'");
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kListedMissions; ++i) {
    SampleShape shape;
    shape.timelines = false;
    shape.k = 1 + i % 3;
    shape.drones = 2 * (1 + (i / 3) % 4);
    MissionRecord r = MakeSampleMission(static_cast<uint64_t>(1000 + i), shape);
    r.study = absl::StrCat("study-", i % 10);
    r.run_index = i / 10;
    absl::StatusOr<SaveResult> saved = loader->SaveMission(r);
    Check(saved.status());
  }
  bench->load_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  absl::StatusOr<SaveResult> full =
      bench->store->SaveMission(MakeSampleMission(7));
  Check(full.status());
  bench->full_mission_id = full->id;
}

void TearDown() {
  bench->store.reset();
  bench->async_store.reset();
  bench->list_store.reset();
  (void)bench->cluster->Stop();
  std::error_code ec;
  std::filesystem::remove_all(bench->dir, ec);
}

// Arg 0: durable commit (the default); 1: synchronous_commit = off.
void BM_SaveMission(benchmark::State& state) {
  PgStore& store = state.range(0) == 0 ? *bench->store : *bench->async_store;
  MissionRecord record = MakeSampleMission(3);  // 8 drones, 4800 samples
  int64_t n = 0;
  for (auto _ : state) {
    record.uid = NewUuid();
    absl::StatusOr<SaveResult> saved = store.SaveMission(record);
    if (!saved.ok()) state.SkipWithError(saved.status().ToString().c_str());
    ++n;
  }
  state.counters["trajectory_rows"] =
      static_cast<double>(record.trajectories.size());
  state.counters["role_intervals"] =
      static_cast<double>(record.role_intervals.size());
  state.counters["captures"] = static_cast<double>(record.captures.size());
  state.SetItemsProcessed(n);
}
BENCHMARK(BM_SaveMission)
    ->ArgName("async_commit")
    ->DenseRange(0, 1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3);

void BM_GetMission(benchmark::State& state) {
  for (auto _ : state) {
    absl::StatusOr<MissionRecord> r =
        bench->store->GetMission(bench->full_mission_id);
    if (!r.ok()) state.SkipWithError(r.status().ToString().c_str());
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_GetMission)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2);

MissionFilter FilterFor(int which) {
  MissionFilter f;
  switch (which) {
    case 0:  // first page, no filter
      break;
    case 1:  // one grid cell
      f.scenario = "A";
      f.variant = Variant::kAD;
      f.k = 2;
      f.drones = 4;
      break;
    case 2:  // one study, second page
      f.study = "study-3";
      f.offset = 50;
      break;
    case 3:  // recent missions of one variant
      f.variant = Variant::kSB;
      f.since = MakeSampleMission(1000 + kListedMissions - 2000).started_at;
      break;
    case 4:  // a hostile value: matches nothing
      f.scenario = "'; DROP TABLE missions; --";
      break;
  }
  return f;
}

void BM_ListMissions(benchmark::State& state) {
  const MissionFilter filter = FilterFor(static_cast<int>(state.range(0)));
  std::vector<double> ms;
  int64_t total = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    absl::StatusOr<MissionPage> page = bench->list_store->ListMissions(filter);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
    if (!page.ok()) state.SkipWithError(page.status().ToString().c_str());
    total = page.ok() ? page->total : -1;
    ms.push_back(elapsed * 1e3);
    state.SetIterationTime(elapsed);
  }
  std::sort(ms.begin(), ms.end());
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p95_ms"] = ms[ms.size() * 95 / 100];
  state.counters["matches"] = static_cast<double>(total);
}
BENCHMARK(BM_ListMissions)
    ->ArgName("filter")
    ->DenseRange(0, 4)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1);

}  // namespace
}  // namespace simcov::storage

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  simcov::storage::SetUp();
  std::printf(
      "stored %d missions (no timelines) in %.1f s: %.2f ms each\n"
      "list filters: 0 none, 1 scenario+variant+k+drones, 2 study (page 2), "
      "3 variant+since, 4 hostile scenario\n",
      simcov::storage::kListedMissions, simcov::storage::bench->load_s,
      1e3 * simcov::storage::bench->load_s / simcov::storage::kListedMissions);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  simcov::storage::TearDown();
  return 0;
}
