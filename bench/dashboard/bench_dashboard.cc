// Latency of the dashboard's /api/missions with 10 000 stored missions under
// 16 concurrent clients (target: p99 <= 50 ms), over HTTP with keep-alive,
// against a throwaway PostgreSQL cluster. Prints p50 / p90 / p99 / max per
// query mix and in total.
//
//   bench_dashboard [--missions 10000] [--clients 16] [--requests 400]
//                   [--db-connections 4] [--no-deep-page] [--cursor]
//                   [--no-vacuum]
//
// After loading, the tables are vacuumed and analysed, as autovacuum does
// within a minute of the load on any real database (--no-vacuum measures
// the state just after the load instead: no statistics, no visibility map).
#include <httplib.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "nlohmann/json.hpp"
#include "services/dashboard/server.h"
#include "services/dashboard/testing/sample_data.h"
#include "storage/pg_store.h"
#include "storage/testing/test_cluster.h"

namespace {

using Clock = std::chrono::steady_clock;

simcov::storage::PgStoreOptions PgOptions(const std::string& conninfo) {
  simcov::storage::PgStoreOptions options;
  options.conninfo = conninfo;
  return options;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i =
      static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

void Print(const char* name, const std::vector<double>& ms) {
  std::printf("%-44s %7zu %8.2f %8.2f %8.2f %8.2f\n", name, ms.size(),
              Percentile(ms, 0.5), Percentile(ms, 0.9), Percentile(ms, 0.99),
              ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end()));
}

}  // namespace

int main(int argc, char** argv) {
  int missions = 10000, clients = 16, requests = 400, connections = 4;
  bool deep_page = true;
  bool cursor = false;
  bool vacuum = true;
  CLI::App app{"dashboard /api/missions latency under concurrent clients"};
  app.add_option("--missions", missions, "stored missions")
      ->capture_default_str();
  app.add_option("--clients", clients, "concurrent HTTP clients")
      ->capture_default_str();
  app.add_option("--requests", requests, "requests per client")
      ->capture_default_str();
  app.add_option("--db-connections", connections,
                 "the dashboard's database connections")
      ->capture_default_str();
  app.add_flag("--deep-page,!--no-deep-page", deep_page,
               "include the page-100 query in the mix");
  app.add_flag("--cursor", cursor,
               "ask for page 100 by cursor (before=ID, as the page does) "
               "instead of offset=4950");
  app.add_flag("--vacuum,!--no-vacuum", vacuum,
               "VACUUM (ANALYZE) after loading, as autovacuum would");
  CLI11_PARSE(app, argc, argv);

  const std::string conninfo =
      simcov::storage::testing::TestCluster::Get().NewDatabase();
  {
    auto store = simcov::storage::PgStore::Connect(PgOptions(conninfo));
    if (!store.ok() || !(*store)->Migrate().ok()) {
      std::fprintf(stderr, "cannot prepare %s\n", conninfo.c_str());
      return 1;
    }
  }
  // Load in two writers (summaries only: no trajectories, as the list
  // never reads them).
  const auto load_start = Clock::now();
  std::atomic<bool> load_failed = false;
  std::vector<std::thread> loaders;
  for (int w = 0; w < 2; ++w) {
    loaders.emplace_back([&, w] {
      auto store = simcov::storage::PgStore::Connect(PgOptions(conninfo));
      if (!store.ok()) {
        load_failed = true;
        return;
      }
      simcov::dashboard::testing::SampleDataOptions data;
      data.timelines = false;
      data.study_missions = missions / 10;
      for (int seed = 1 + w; seed <= missions; seed += 2) {
        auto r = simcov::dashboard::testing::SampleMissionWithScene(seed, data);
        if (!r.ok() || !(*store)->SaveMission(*r).ok()) {
          load_failed = true;
          return;
        }
      }
    });
  }
  for (std::thread& t : loaders) t.join();
  if (load_failed) {
    std::fprintf(stderr, "loading missions failed\n");
    return 1;
  }
  std::printf("stored %d missions in %.1f s\n", missions,
              std::chrono::duration<double>(Clock::now() - load_start).count());
  if (vacuum) {
    for (const char* table : {"missions", "studies"}) {
      absl::StatusOr<std::string> done = simcov::storage::testing::ExecSql(
          conninfo, std::string("VACUUM (ANALYZE) ") + table);
      if (!done.ok()) {
        std::fprintf(stderr, "%s\n", done.status().ToString().c_str());
        return 1;
      }
    }
  }

  simcov::dashboard::DashboardOptions options;
  options.listen = "127.0.0.1:0";
  options.db = conninfo;
  options.db_connections = connections;
  options.threads = clients + 4;
  simcov::dashboard::DashboardServer server(
      options, simcov::dashboard::PgStoreOpener(conninfo));
  absl::StatusOr<int> port = server.Bind();
  if (!port.ok()) {
    std::fprintf(stderr, "%s\n", port.status().ToString().c_str());
    return 1;
  }
  std::thread serving([&] { (void)server.Serve(); });

  // Page 100 by cursor: page 99's next_before, as the page follows it.
  std::string page_100 = "/api/missions?offset=4950";
  if (cursor) {
    httplib::Client c("127.0.0.1", *port);
    httplib::Result r = c.Get("/api/missions?offset=4900");
    if (!r || r->status != 200) {
      std::fprintf(stderr, "cannot read page 99\n");
      server.Stop();
      serving.join();
      return 1;
    }
    page_100 = "/api/missions?before=" +
               nlohmann::json::parse(r->body)["next_before"].dump();
  }

  // The table's queries: first page, a filtered cell, a deep page, a study.
  std::vector<std::pair<const char*, std::string>> kQueries = {
      {"first page (50)", "/api/missions"},
      {"scenario+variant+k+drones",
       "/api/missions?scenario=A&variant=SB&k=2&drones=4"},
      {cursor ? "page 100 (before=, cursor)" : "page 100 (offset 4950)",
       page_100},
      {"study, second page", "/api/missions?study=paper&offset=50"},
  };
  if (!deep_page) kQueries.erase(kQueries.begin() + 2);
  std::vector<std::vector<std::vector<double>>> ms(
      clients, std::vector<std::vector<double>>(kQueries.size()));
  std::atomic<int> errors = 0;
  // Warm-up: open every connection of the pool (concurrent requests; one
  // client would only ever use one), fill caches.
  {
    std::vector<std::thread> warm;
    for (int c = 0; c < std::max(clients, connections); ++c) {
      warm.emplace_back([&] {
        httplib::Client client("127.0.0.1", *port);
        for (int i = 0; i < 5; ++i) {
          for (const auto& q : kQueries) (void)client.Get(q.second.c_str());
        }
      });
    }
    for (std::thread& t : warm) t.join();
  }
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      httplib::Client client("127.0.0.1", *port);
      client.set_keep_alive(true);
      client.set_tcp_nodelay(true);
      for (int i = 0; i < requests; ++i) {
        const size_t q = static_cast<size_t>(i + c) % kQueries.size();
        const auto t0 = Clock::now();
        httplib::Result r = client.Get(kQueries[q].second.c_str());
        const double elapsed =
            std::chrono::duration<double, std::milli>(Clock::now() - t0)
                .count();
        if (!r || r->status != 200) {
          ++errors;
          continue;
        }
        ms[c][q].push_back(elapsed);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  const double wall_s =
      std::chrono::duration<double>(Clock::now() - start).count();
  server.Stop();
  serving.join();

  std::printf(
      "\n/api/missions over %d missions%s, %d concurrent keep-alive clients, "
      "%d database connections\n",
      missions, vacuum ? " (vacuumed)" : " (just loaded)", clients,
      connections);
  std::printf("%-44s %7s %8s %8s %8s %8s\n", "query", "n", "p50 ms", "p90 ms",
              "p99 ms", "max ms");
  std::vector<double> all;
  for (size_t q = 0; q < kQueries.size(); ++q) {
    std::vector<double> one;
    for (int c = 0; c < clients; ++c) {
      one.insert(one.end(), ms[c][q].begin(), ms[c][q].end());
    }
    all.insert(all.end(), one.begin(), one.end());
    Print(kQueries[q].first, one);
  }
  Print("all", all);
  std::printf(
      "throughput %.0f requests/s, %d errors; target p99 <= 50 ms: %s\n",
      static_cast<double>(all.size()) / wall_s, errors.load(),
      Percentile(all, 0.99) <= 50 ? "met" : "NOT met");
  return errors == 0 ? 0 : 1;
}
