// Store on PostgreSQL (>= 13) through libpq. Every value travels as a
// statement parameter (PQexecParams) or as COPY data, never as SQL text.
#ifndef SIMCOV_STORAGE_PG_STORE_H_
#define SIMCOV_STORAGE_PG_STORE_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "storage/store.h"

struct pg_conn;  // libpq's PGconn; libpq-fe.h stays inside pg_store.cc

namespace simcov::storage {

struct PgStoreOptions {
  // libpq connection string or URL ("host=/x dbname=simcov",
  // "postgresql://user@host/db"); libpq's defaults fill what it leaves out.
  std::string conninfo;
  // Seconds to wait for a connection before giving up (UNAVAILABLE); a
  // conninfo's own connect_timeout wins.
  int connect_timeout_s = 5;
  // Fault injection for tests: called inside SaveMission's transaction after
  // each write step ("mission", "objects", "drones", "messages",
  // "role_intervals", "captures", "trajectories"); a non-OK status aborts
  // the transaction and is returned.
  std::function<absl::Status(absl::string_view step)> after_write_step;

  absl::Status Validate() const;
};

class PgStore final : public Store {
 public:
  // Connects; does not migrate. UNAVAILABLE when the server cannot be reached.
  static absl::StatusOr<std::unique_ptr<PgStore>> Connect(
      PgStoreOptions options);
  ~PgStore() override;
  PgStore(const PgStore&) = delete;
  PgStore& operator=(const PgStore&) = delete;

  absl::Status Migrate() override;
  absl::StatusOr<SaveResult> SaveMission(const MissionRecord& record) override;
  absl::StatusOr<MissionRecord> GetMission(int64_t id) override;
  absl::StatusOr<MissionPage> ListMissions(
      const MissionFilter& filter) override;
  absl::StatusOr<std::vector<StudyInfo>> ListStudies() override;
  absl::StatusOr<StudySummary> SummariseStudy(const std::string& name) override;
  absl::StatusOr<bool> HasRun(const std::string& study,
                              const RunKey& key) override;

  // Applies the embedded migrations up to schema version `target` only
  // (1..newest), as Migrate() does for all of them; a database already
  // past it is left as it is. For tests of a migration over the rows of an
  // older schema.
  absl::Status MigrateTo(int target);

  // Highest version recorded in schema_migrations; 0 on an empty database.
  absl::StatusOr<int> SchemaVersion();

  // Where this store is connected, without any password ("host=... port=...
  // dbname=... user=...").
  std::string Describe() const;

 private:
  PgStore(PgStoreOptions options, pg_conn* conn);

  // Re-establishes a broken connection; UNAVAILABLE when it stays broken.
  absl::Status EnsureConnected();
  absl::Status ConfigureSession();
  absl::StatusOr<SaveResult> SaveInTransaction(const MissionRecord& record);
  absl::StatusOr<MissionRecord> ReadMission(int64_t id);
  absl::Status Step(absl::string_view step);

  PgStoreOptions options_;
  pg_conn* conn_;     // owned
  std::mutex mutex_;  // serialises every use of conn_
  // This session's prepared statements: SQL text -> statement name (cleared
  // when the connection is re-established), and the names handed out.
  std::map<std::string, std::string> prepared_;
  int64_t statements_prepared_ = 0;
};

}  // namespace simcov::storage

#endif  // SIMCOV_STORAGE_PG_STORE_H_
