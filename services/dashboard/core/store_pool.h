// A small pool of store connections shared by the dashboard's request
// threads. Connections open lazily, so the dashboard starts (and keeps
// running) while the database is down; a connection that reports
// UNAVAILABLE is dropped and the call is tried once more on a fresh one, so
// a restarted database is reached again on the next request.
#ifndef SIMCOV_SERVICES_DASHBOARD_CORE_STORE_POOL_H_
#define SIMCOV_SERVICES_DASHBOARD_CORE_STORE_POOL_H_

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "storage/store.h"

namespace simcov::dashboard {

class StorePool {
 public:
  // Opens one connection; UNAVAILABLE when the database cannot be reached.
  using Opener =
      std::function<absl::StatusOr<std::unique_ptr<storage::Store>>()>;

  // REQUIRES: size >= 1. At most `size` connections are open at once;
  // callers beyond that wait for one to be released.
  StorePool(Opener opener, int size);
  StorePool(const StorePool&) = delete;
  StorePool& operator=(const StorePool&) = delete;

  // Runs `fn` on a pooled connection. When the connection cannot be opened
  // or `fn` returns UNAVAILABLE, the connection is discarded and `fn` runs
  // once more on a newly opened one; the second outcome is returned.
  template <class T>
  absl::StatusOr<T> Run(
      const std::function<absl::StatusOr<T>(storage::Store&)>& fn) {
    absl::StatusOr<T> result = absl::UnavailableError("not run");
    for (int attempt = 0; attempt < 2; ++attempt) {
      absl::StatusOr<std::unique_ptr<storage::Store>> store = Acquire();
      if (!store.ok()) {
        result = store.status();
        continue;
      }
      result = fn(**store);
      const bool unavailable =
          !result.ok() && absl::IsUnavailable(result.status());
      Release(std::move(*store), /*healthy=*/!unavailable);
      if (!unavailable) break;
    }
    return result;
  }

  // Connections currently open (idle or in use).
  int open_connections();

 private:
  absl::StatusOr<std::unique_ptr<storage::Store>> Acquire();
  void Release(std::unique_ptr<storage::Store> store, bool healthy);

  const Opener opener_;
  const int size_;
  std::mutex mutex_;
  std::condition_variable released_;
  std::vector<std::unique_ptr<storage::Store>> idle_;  // guarded by mutex_
  int open_ = 0;  // idle + in use; guarded by mutex_
};

}  // namespace simcov::dashboard

#endif  // SIMCOV_SERVICES_DASHBOARD_CORE_STORE_POOL_H_
