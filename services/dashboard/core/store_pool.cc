#include "services/dashboard/core/store_pool.h"

#include <utility>

namespace simcov::dashboard {

StorePool::StorePool(Opener opener, int size)
    : opener_(std::move(opener)), size_(size < 1 ? 1 : size) {}

int StorePool::open_connections() {
  std::lock_guard lock(mutex_);
  return open_;
}

absl::StatusOr<std::unique_ptr<storage::Store>> StorePool::Acquire() {
  {
    std::unique_lock lock(mutex_);
    released_.wait(lock, [&] { return !idle_.empty() || open_ < size_; });
    if (!idle_.empty()) {
      std::unique_ptr<storage::Store> store = std::move(idle_.back());
      idle_.pop_back();
      return store;
    }
    ++open_;  // reserve the slot; the connection opens outside the lock
  }
  absl::StatusOr<std::unique_ptr<storage::Store>> store = opener_();
  if (!store.ok() || *store == nullptr) {
    {
      std::lock_guard lock(mutex_);
      --open_;
    }
    released_.notify_one();
    if (store.ok())
      return absl::InternalError("the store opener returned null");
    return store.status();
  }
  return store;
}

void StorePool::Release(std::unique_ptr<storage::Store> store, bool healthy) {
  {
    std::lock_guard lock(mutex_);
    if (healthy) {
      idle_.push_back(std::move(store));
    } else {
      --open_;
    }
  }
  released_.notify_one();
  // A discarded store closes here, outside the lock.
}

}  // namespace simcov::dashboard
