// How the simcov commands find their database: --db, else $SIMCOV_DB, else
// the embedded cluster under var/ (started on demand). Every command that
// reaches the database also stores what waits in the spool.
#ifndef SIMCOV_STORAGE_OPEN_STORE_H_
#define SIMCOV_STORAGE_OPEN_STORE_H_

#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "storage/embedded_cluster.h"
#include "storage/mission.h"
#include "storage/spool.h"
#include "storage/store.h"

namespace simcov::storage {

// Environment variables read here (and nowhere else).
inline constexpr char kDbEnvVar[] = "SIMCOV_DB";           // conninfo or URL
inline constexpr char kVarDirEnvVar[] = "SIMCOV_VAR_DIR";  // var/ override

// $SIMCOV_VAR_DIR, else the var/ directory of the source tree simcov was
// built from.
std::string VarDir();
std::string SpoolDir();  // VarDir()/spool

// The embedded cluster's options for VarDir().
ClusterOptions EmbeddedClusterOptions();

// Where OpenStore connects: the flag, else $SIMCOV_DB; std::nullopt means
// the embedded cluster.
std::optional<std::string> ExternalConninfo(const std::string& db_flag);

struct OpenOptions {
  bool flush_spool = true;  // store spooled missions once connected
};

// Connects (starting the embedded cluster when it is the target), migrates,
// and flushes the spool (a flush problem is logged, not returned).
absl::StatusOr<std::unique_ptr<Store>> OpenStore(const std::string& db_flag,
                                                 OpenOptions options);
absl::StatusOr<std::unique_ptr<Store>> OpenStore(const std::string& db_flag);

// What became of a finished mission.
struct SaveOutcome {
  std::optional<int64_t> mission_id;  // set when stored
  std::string spool_path;             // set when spooled instead
  absl::Status store_error;           // why it was spooled
};

// Stores the mission; when the database cannot take it (unreachable, not
// startable, incompatible), spools it instead. INVALID_ARGUMENT for a record
// that could never be stored (nothing is written then).
absl::StatusOr<SaveOutcome> SaveOrSpool(const std::string& db_flag,
                                        const MissionRecord& record);

}  // namespace simcov::storage

#endif  // SIMCOV_STORAGE_OPEN_STORE_H_
