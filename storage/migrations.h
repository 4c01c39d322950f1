// The schema migrations compiled into the binary from storage/migrations/.
#ifndef SIMCOV_STORAGE_MIGRATIONS_H_
#define SIMCOV_STORAGE_MIGRATIONS_H_

#include <vector>

#include "absl/strings/string_view.h"

namespace simcov::storage {

struct Migration {
  int version = 0;         // schema version it brings the database to
  absl::string_view name;  // file name without .sql, e.g. "0001_initial"
  absl::string_view sql;   // the file's text; may hold several statements
};

// In version order, versions 1, 2, 3, ... without gaps.
const std::vector<Migration>& EmbeddedMigrations();

}  // namespace simcov::storage

#endif  // SIMCOV_STORAGE_MIGRATIONS_H_
