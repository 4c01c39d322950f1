// Assertions on absl::Status / absl::StatusOr<T> for the storage tests.
#ifndef SIMCOV_STORAGE_TESTING_STATUS_TESTING_H_
#define SIMCOV_STORAGE_TESTING_STATUS_TESTING_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace simcov::storage::testing {

inline absl::Status StatusOf(const absl::Status& s) { return s; }
template <class T>
absl::Status StatusOf(const absl::StatusOr<T>& s) {
  return s.status();
}

}  // namespace simcov::storage::testing

#define SIMCOV_ASSERT_OK(expr)                          \
  do {                                                  \
    const absl::Status simcov_status_ =                 \
        ::simcov::storage::testing::StatusOf(expr);     \
    ASSERT_TRUE(simcov_status_.ok()) << simcov_status_; \
  } while (0)

#define SIMCOV_EXPECT_OK(expr)                          \
  do {                                                  \
    const absl::Status simcov_status_ =                 \
        ::simcov::storage::testing::StatusOf(expr);     \
    EXPECT_TRUE(simcov_status_.ok()) << simcov_status_; \
  } while (0)

#endif  // SIMCOV_STORAGE_TESTING_STATUS_TESTING_H_
