#include "storage/open_store.h"

#include <cstdlib>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "spdlog/spdlog.h"
#include "storage/pg_store.h"

#ifndef SIMCOV_DEFAULT_VAR_DIR
#error "SIMCOV_DEFAULT_VAR_DIR must name the default var/ directory"
#endif

namespace simcov::storage {

std::string VarDir() {
  const char* env = std::getenv(kVarDirEnvVar);
  if (env != nullptr && *env != '\0') return env;
  return SIMCOV_DEFAULT_VAR_DIR;
}

std::string SpoolDir() {
  return (std::filesystem::path(VarDir()) / "spool").string();
}

ClusterOptions EmbeddedClusterOptions() {
  ClusterOptions options;
  options.var_dir = VarDir();
  return options;
}

std::optional<std::string> ExternalConninfo(const std::string& db_flag) {
  if (!db_flag.empty()) return db_flag;
  const char* env = std::getenv(kDbEnvVar);
  if (env != nullptr && *env != '\0') return std::string(env);
  return std::nullopt;
}

absl::StatusOr<std::unique_ptr<Store>> OpenStore(const std::string& db_flag,
                                                 OpenOptions options) {
  PgStoreOptions pg;
  if (std::optional<std::string> external = ExternalConninfo(db_flag)) {
    pg.conninfo = *external;
  } else {
    EmbeddedCluster cluster(EmbeddedClusterOptions());
    if (absl::Status s = cluster.Start(); !s.ok()) return s;
    absl::StatusOr<std::string> conninfo = cluster.ConnInfo();
    if (!conninfo.ok()) return conninfo.status();
    pg.conninfo = *conninfo;
  }
  absl::StatusOr<std::unique_ptr<PgStore>> store =
      PgStore::Connect(std::move(pg));
  if (!store.ok()) return store.status();
  if (absl::Status s = (*store)->Migrate(); !s.ok()) return s;
  if (options.flush_spool) {
    absl::StatusOr<FlushReport> report = FlushSpool(**store, SpoolDir());
    if (!report.ok()) {
      spdlog::warn("spooled missions stay in {}: {}", SpoolDir(),
                   report.status().ToString());
    } else {
      if (report->stored > 0) {
        spdlog::info("stored {} spooled mission(s) from {}", report->stored,
                     SpoolDir());
      }
      for (const std::string& r : report->rejected) {
        spdlog::warn("spooled mission rejected, moved to {}/rejected: {}",
                     SpoolDir(), r);
      }
    }
  }
  return std::unique_ptr<Store>(std::move(*store));
}

absl::StatusOr<std::unique_ptr<Store>> OpenStore(const std::string& db_flag) {
  return OpenStore(db_flag, OpenOptions{});
}

absl::StatusOr<SaveOutcome> SaveOrSpool(const std::string& db_flag,
                                        const MissionRecord& record) {
  if (absl::Status s = Validate(record); !s.ok()) {
    return KeepRejectedMission(record, SpoolDir(), s);
  }
  SaveOutcome outcome;
  absl::StatusOr<std::unique_ptr<Store>> store = OpenStore(db_flag);
  if (store.ok()) {
    absl::StatusOr<SaveResult> saved = (*store)->SaveMission(record);
    if (saved.ok()) {
      outcome.mission_id = saved->id;
      return outcome;
    }
    if (absl::IsInvalidArgument(saved.status())) {
      return KeepRejectedMission(record, SpoolDir(), saved.status());
    }
    outcome.store_error = saved.status();
  } else {
    outcome.store_error = store.status();
  }
  absl::StatusOr<std::string> path = SpoolMission(record, SpoolDir());
  if (!path.ok()) {
    return absl::InternalError(absl::StrCat(
        "the mission could be neither stored (", outcome.store_error.message(),
        ") nor spooled (", path.status().message(), ")"));
  }
  outcome.spool_path = *path;
  return outcome;
}

}  // namespace simcov::storage
