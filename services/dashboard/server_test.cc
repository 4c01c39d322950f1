// The dashboard over HTTP against a real PostgreSQL: every endpoint, the
// page, read-only sessions, and a database that goes away and comes back.
#include "services/dashboard/server.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <memory>
#include <string>
#include <thread>

#include "nlohmann/json.hpp"
#include "storage/mission_json.h"
#include "storage/pg_store.h"
#include "storage/testing/sample_mission.h"
#include "storage/testing/test_cluster.h"

namespace simcov::dashboard {
namespace {

using nlohmann::json;
using storage::testing::TestCluster;

simcov::storage::PgStoreOptions PgOptions(const std::string& conninfo) {
  simcov::storage::PgStoreOptions options;
  options.conninfo = conninfo;
  return options;
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    conninfo_ = TestCluster::Get().NewDatabase();
    auto store = storage::PgStore::Connect(PgOptions(conninfo_));
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE((*store)->Migrate().ok());
    storage::testing::SampleShape shape;
    shape.drones = 4;
    shape.duration_s = 120;
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      storage::MissionRecord r =
          storage::testing::MakeSampleMission(seed, shape);
      if (seed <= 3) r.study = "paper";
      auto saved = (*store)->SaveMission(r);
      ASSERT_TRUE(saved.ok()) << saved.status();
      ids_.push_back(saved->id);
    }
    Start(conninfo_);
  }

  void Start(const std::string& conninfo) {
    DashboardOptions options;
    options.listen = "127.0.0.1:0";
    options.db = conninfo;
    options.threads = 4;
    server_ =
        std::make_unique<DashboardServer>(options, PgStoreOpener(conninfo));
    absl::StatusOr<int> port = server_->Bind();
    ASSERT_TRUE(port.ok()) << port.status();
    thread_ = std::thread([this] { (void)server_->Serve(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", *port);
  }

  void TearDown() override {
    if (server_) server_->Stop();
    if (thread_.joinable()) thread_.join();
  }

  // Status and parsed body of GET `path`.
  std::pair<int, json> Get(const std::string& path) {
    httplib::Result r = client_->Get(path.c_str());
    if (!r) return {0, json()};
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json") << path;
    return {r->status, json::parse(r->body, nullptr, false)};
  }

  std::string conninfo_;
  std::vector<int64_t> ids_;
  std::unique_ptr<DashboardServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ServerTest, ListsFiltersAndPagesStoredMissions) {
  auto [status, body] = Get("/api/missions");
  ASSERT_EQ(status, 200) << body;
  EXPECT_EQ(body["total"], 6);
  ASSERT_EQ(body["missions"].size(), 6u);
  EXPECT_EQ(body["missions"][0]["id"], ids_.back());

  std::tie(status, body) = Get("/api/missions?variant=AD&scenario=");
  ASSERT_EQ(status, 200);
  EXPECT_EQ(body["total"], 1);  // seed 4
  EXPECT_EQ(body["missions"][0]["seed"], 4);

  std::tie(status, body) = Get("/api/missions?study=paper&limit=2&offset=1");
  ASSERT_EQ(status, 200);
  EXPECT_EQ(body["total"], 3);
  ASSERT_EQ(body["missions"].size(), 2u);
  EXPECT_EQ(body["missions"][0]["id"], ids_[1]);

  // By cursor: pages of 4 and 2, older, then back newer.
  std::tie(status, body) = Get("/api/missions?limit=4");
  ASSERT_EQ(status, 200);
  EXPECT_TRUE(body["prev_after"].is_null());
  ASSERT_EQ(body["next_before"], ids_[2]);
  std::tie(status, body) =
      Get("/api/missions?limit=4&before=" + body["next_before"].dump());
  ASSERT_EQ(status, 200) << body;
  ASSERT_EQ(body["missions"].size(), 2u);
  EXPECT_EQ(body["missions"][0]["id"], ids_[1]);
  EXPECT_EQ(body["missions"][1]["id"], ids_[0]);
  EXPECT_EQ(body["offset"], 4);
  EXPECT_EQ(body["total"], 6);
  EXPECT_TRUE(body["next_before"].is_null());
  ASSERT_EQ(body["prev_after"], ids_[1]);
  std::tie(status, body) =
      Get("/api/missions?limit=4&after=" + body["prev_after"].dump());
  ASSERT_EQ(status, 200) << body;
  ASSERT_EQ(body["missions"].size(), 4u);
  EXPECT_EQ(body["missions"][0]["id"], ids_[5]);
  EXPECT_EQ(body["missions"][3]["id"], ids_[2]);
  EXPECT_EQ(body["offset"], 0);
  EXPECT_TRUE(body["prev_after"].is_null());
  std::tie(status, body) = Get("/api/missions?study=paper&limit=2&before=" +
                               std::to_string(ids_[2]));
  ASSERT_EQ(status, 200) << body;
  EXPECT_EQ(body["total"], 3);
  EXPECT_EQ(body["offset"], 1);
  ASSERT_EQ(body["missions"].size(), 2u);
  EXPECT_EQ(body["missions"][0]["id"], ids_[1]);

  // A hostile value is only a value.
  std::tie(status, body) =
      Get("/api/missions?scenario=%27%3B%20DROP%20TABLE%20missions%3B%20--");
  ASSERT_EQ(status, 200);
  EXPECT_EQ(body["total"], 0);
  EXPECT_EQ(Get("/api/missions").second["total"], 6);
}

TEST_F(ServerTest, BadParametersAre400) {
  for (const char* query :
       {"k=zero", "variant=XY", "drones=0", "limit=5000", "offset=-2",
        "since=soon", "colour=red", "before=0", "after=x", "offset=5&before=3",
        "after=2&before=9"}) {
    auto [status, body] = Get(std::string("/api/missions?") + query);
    EXPECT_EQ(status, 400) << query;
    const std::string name =
        std::string(query).substr(0, std::string(query).find('='));
    EXPECT_EQ(body["parameter"], name) << query;
  }
}

TEST_F(ServerTest, MissionDetailIsTheStoredRecord) {
  auto [status, body] = Get("/api/missions/" + std::to_string(ids_[2]));
  ASSERT_EQ(status, 200);
  auto store = storage::PgStore::Connect(PgOptions(conninfo_));
  ASSERT_TRUE(store.ok());
  auto record = (*store)->GetMission(ids_[2]);
  ASSERT_TRUE(record.ok());
  json full = storage::ToJson(*record, storage::JsonDetail::kFull);
  for (const char* key : {"uid", "objects", "drone_stats", "messages",
                          "role_intervals", "trajectories", "config"}) {
    EXPECT_EQ(body[key], full[key]) << key;
  }
  ASSERT_EQ(body["captures"].size(), full["captures"].size());
  EXPECT_EQ(body["captures"][0]["positions_at_capture"].size(),
            record->captures[0].drone_ids.size());

  EXPECT_EQ(Get("/api/missions/987654").first, 404);
  auto [bad, error] = Get("/api/missions/seven");
  EXPECT_EQ(bad, 400);
  EXPECT_EQ(error["parameter"], "id");
}

TEST_F(ServerTest, StudiesAndTheirSummary) {
  auto [status, body] = Get("/api/studies");
  ASSERT_EQ(status, 200);
  ASSERT_EQ(body["studies"].size(), 1u);
  EXPECT_EQ(body["studies"][0]["name"], "paper");
  EXPECT_EQ(body["studies"][0]["missions"], 3);

  std::tie(status, body) = Get("/api/studies/paper/summary");
  ASSERT_EQ(status, 200);
  EXPECT_EQ(body["name"], "paper");
  int64_t runs = 0;
  for (const json& cell : body["cells"]) runs += cell["runs"].get<int64_t>();
  EXPECT_EQ(runs, 3);
  EXPECT_FALSE(body["delta_by_variant"].empty());
  EXPECT_EQ(Get("/api/studies/other/summary").first, 404);
}

TEST_F(ServerTest, ServesTheEmbeddedPage) {
  httplib::Result r = client_->Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(r->body.find("<title>simcov"), std::string::npos);
  r = client_->Get("/app.js");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"),
            "text/javascript; charset=utf-8");
  EXPECT_NE(r->body.find("/api/missions"), std::string::npos);
  r = client_->Get("/nothing.html");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(Get("/api/nothing").first, 404);
}

TEST_F(ServerTest, WritesAreRefused) {
  httplib::Result r = client_->Post("/api/missions", "{}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  r = client_->Delete("/api/missions/1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  // The sessions it opens cannot write either.
  absl::StatusOr<std::string> created = storage::testing::ExecSql(
      ReadOnlyConninfo(conninfo_), "CREATE TABLE intruder (x int)");
  ASSERT_FALSE(created.ok());
  EXPECT_NE(std::string(created.status().message()).find("read-only"),
            std::string::npos)
      << created.status();
}

TEST_F(ServerTest, DatabaseWithoutSchemaIs503) {
  TearDown();
  const std::string empty = TestCluster::Get().NewDatabase();
  Start(empty);
  auto [status, body] = Get("/api/missions");
  EXPECT_EQ(status, 503);
  EXPECT_NE(body["error"].get<std::string>().find("no simcov schema"),
            std::string::npos)
      << body;
}

TEST_F(ServerTest, UnreachableDatabaseIs503AndTheServerStaysUp) {
  TearDown();
  Start("host=/nonexistent-simcov-socket-dir dbname=simcov connect_timeout=2");
  for (int i = 0; i < 2; ++i) {
    auto [status, body] = Get("/api/missions");
    EXPECT_EQ(status, 503);
    EXPECT_EQ(body["code"], "UNAVAILABLE");
  }
  auto [status, body] = Get("/healthz");
  EXPECT_EQ(status, 200);
  EXPECT_EQ(body["database"], "down");
}

// Last: stops and restarts the binary's cluster.
TEST_F(ServerTest, ZzDatabaseRestartIs503ThenServedAgain) {
  ASSERT_EQ(Get("/api/missions").first, 200);  // a pooled connection exists
  ASSERT_TRUE(TestCluster::Get().cluster().Stop().ok());
  auto [status, body] = Get("/api/missions");
  EXPECT_EQ(status, 503) << body;
  EXPECT_EQ(Get("/api/missions/" + std::to_string(ids_[0])).first, 503);
  EXPECT_EQ(Get("/healthz").second["database"], "down");
  ASSERT_TRUE(TestCluster::Get().cluster().Start().ok());
  std::tie(status, body) = Get("/api/missions");
  EXPECT_EQ(status, 200) << body;
  EXPECT_EQ(body["total"], 6);
}

}  // namespace
}  // namespace simcov::dashboard
