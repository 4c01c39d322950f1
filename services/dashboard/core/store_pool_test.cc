#include "services/dashboard/core/store_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace simcov::dashboard {
namespace {

// A store that only counts; every method but ListStudies is unused here.
class CountingStore final : public storage::Store {
 public:
  absl::Status Migrate() override { return absl::OkStatus(); }
  absl::StatusOr<storage::SaveResult> SaveMission(
      const storage::MissionRecord&) override {
    return absl::UnimplementedError("");
  }
  absl::StatusOr<storage::MissionRecord> GetMission(int64_t) override {
    return absl::UnimplementedError("");
  }
  absl::StatusOr<storage::MissionPage> ListMissions(
      const storage::MissionFilter&) override {
    return absl::UnimplementedError("");
  }
  absl::StatusOr<std::vector<storage::StudyInfo>> ListStudies() override {
    return std::vector<storage::StudyInfo>{};
  }
  absl::StatusOr<storage::StudySummary> SummariseStudy(
      const std::string&) override {
    return absl::UnimplementedError("");
  }
  absl::StatusOr<bool> HasRun(const std::string&,
                              const storage::RunKey&) override {
    return false;
  }
};

StorePool::Opener CountingOpener(std::atomic<int>* opened) {
  return [opened]() -> absl::StatusOr<std::unique_ptr<storage::Store>> {
    ++*opened;
    return std::make_unique<CountingStore>();
  };
}

TEST(StorePoolTest, ReusesAnIdleConnection) {
  std::atomic<int> opened = 0;
  StorePool pool(CountingOpener(&opened), 4);
  for (int i = 0; i < 10; ++i) {
    absl::StatusOr<int> r =
        pool.Run<int>([](storage::Store&) -> absl::StatusOr<int> { return 7; });
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(*r, 7);
  }
  EXPECT_EQ(opened, 1);
  EXPECT_EQ(pool.open_connections(), 1);
}

TEST(StorePoolTest, UnavailableDropsTheConnectionAndRetriesOnceOnANewOne) {
  std::atomic<int> opened = 0;
  StorePool pool(CountingOpener(&opened), 2);
  int calls = 0;
  absl::StatusOr<int> r =
      pool.Run<int>([&](storage::Store&) -> absl::StatusOr<int> {
        return ++calls == 1
                   ? absl::StatusOr<int>(absl::UnavailableError("lost"))
                   : absl::StatusOr<int>(calls);
      });
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(*r, 2);
  EXPECT_EQ(opened, 2);
  EXPECT_EQ(pool.open_connections(), 1);

  // Unavailable twice: the error is returned and no connection kept.
  r = pool.Run<int>([](storage::Store&) -> absl::StatusOr<int> {
    return absl::UnavailableError("down");
  });
  EXPECT_TRUE(absl::IsUnavailable(r.status()));
  EXPECT_EQ(pool.open_connections(), 0);

  // Other errors keep the connection and are not retried.
  calls = 0;
  r = pool.Run<int>([&](storage::Store&) -> absl::StatusOr<int> {
    ++calls;
    return absl::NotFoundError("no");
  });
  EXPECT_TRUE(absl::IsNotFound(r.status()));
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(pool.open_connections(), 1);
}

TEST(StorePoolTest, NeverOpensMoreThanItsSize) {
  std::atomic<int> opened = 0;
  StorePool pool(CountingOpener(&opened), 3);
  std::atomic<int> in_use = 0, most = 0;
  std::vector<std::thread> threads;
  for (int t = 0; t < 12; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 50; ++i) {
        (void)pool.Run<int>([&](storage::Store&) -> absl::StatusOr<int> {
          const int now = ++in_use;
          int seen = most.load();
          while (now > seen && !most.compare_exchange_weak(seen, now)) {
          }
          std::this_thread::yield();
          --in_use;
          return 0;
        });
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_LE(most.load(), 3);
  EXPECT_LE(opened.load(), 3);
  EXPECT_GE(opened.load(), 1);
}

}  // namespace
}  // namespace simcov::dashboard
