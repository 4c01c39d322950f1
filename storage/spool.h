// The spool: missions that ended while the database was unreachable wait in
// var/spool/<uid>.json (the full JSON of mission_json.h) until a command
// reaches the database again.
#ifndef SIMCOV_STORAGE_SPOOL_H_
#define SIMCOV_STORAGE_SPOOL_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "storage/mission.h"
#include "storage/store.h"

namespace simcov::storage {

// Writes `record` to <spool_dir>/<uid>.json atomically (temporary file,
// fsync, rename) and returns the path. REQUIRES Validate(record).
absl::StatusOr<std::string> SpoolMission(const MissionRecord& record,
                                         const std::string& spool_dir);

struct FlushReport {
  int stored = 0;          // missions the flush stored
  int already_stored = 0;  // files whose mission the store already held
  // Files that can never be stored (not JSON, invalid record), moved to
  // <spool_dir>/rejected/ with the reason.
  std::vector<std::string> rejected;
};

// Stores each spooled mission once and deletes its file. Idempotent even
// when interrupted: a mission stored but not yet deleted is recognised by
// its uid the next time. Stops at the first UNAVAILABLE (the files stay).
// A missing spool_dir is an empty spool.
absl::StatusOr<FlushReport> FlushSpool(Store& store,
                                       const std::string& spool_dir);

// A record the store refuses as invalid is kept, not lost: written as is to
// <spool_dir>/rejected/<uid>.json. Returns INVALID_ARGUMENT with `why` and
// the file's path (or, when even that fails, why it could not be written).
absl::Status KeepRejectedMission(const MissionRecord& record,
                                 const std::string& spool_dir,
                                 const absl::Status& why);

// The *.json files waiting in spool_dir, sorted.
std::vector<std::string> SpooledFiles(const std::string& spool_dir);

}  // namespace simcov::storage

#endif  // SIMCOV_STORAGE_SPOOL_H_
