#include "services/dashboard/core/options.h"

#include <gtest/gtest.h>

namespace simcov::dashboard {
namespace {

TEST(ParseHostPortTest, AcceptsHostPortAndBracketedIpv6) {
  std::string host;
  int port = -1;
  ASSERT_TRUE(ParseHostPort("127.0.0.1:8080", &host, &port).ok());
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 8080);
  ASSERT_TRUE(ParseHostPort("0.0.0.0:0", &host, &port).ok());
  EXPECT_EQ(port, 0);
  ASSERT_TRUE(ParseHostPort("[::1]:9", &host, &port).ok());
  EXPECT_EQ(host, "::1");
  EXPECT_EQ(port, 9);
}

TEST(ParseHostPortTest, RejectsNamingTheValue) {
  for (const char* bad : {"8080", ":8080", "host:", "host:65536", "host:-1",
                          "host:80x", "::1:80", "[::1:80"}) {
    std::string host;
    int port = 0;
    absl::Status s = ParseHostPort(bad, &host, &port);
    EXPECT_TRUE(absl::IsInvalidArgument(s)) << bad;
    EXPECT_NE(std::string(s.message()).find(std::string("'") + bad + "'"),
              std::string::npos)
        << s;
  }
}

TEST(DashboardOptionsTest, Validate) {
  DashboardOptions o;
  o.db = "host=/tmp dbname=simcov";
  EXPECT_TRUE(o.Validate().ok());
  DashboardOptions no_db;
  EXPECT_NE(std::string(no_db.Validate().message()).find("--db"),
            std::string::npos);
  o.db_connections = 0;
  EXPECT_NE(std::string(o.Validate().message()).find("--db-connections"),
            std::string::npos);
  o.db_connections = 1;
  o.threads = 0;
  EXPECT_NE(std::string(o.Validate().message()).find("--threads"),
            std::string::npos);
  o.threads = 4;
  o.log_level = "loud";
  EXPECT_NE(std::string(o.Validate().message()).find("'loud'"),
            std::string::npos);
}

TEST(ReadOnlyConninfoTest, BothLibpqForms) {
  EXPECT_EQ(ReadOnlyConninfo("host=/tmp/x dbname=simcov"),
            "host=/tmp/x dbname=simcov "
            "options='-c default_transaction_read_only=on'");
  EXPECT_EQ(ReadOnlyConninfo("postgresql://u@db/simcov"),
            "postgresql://u@db/simcov"
            "?options=-c%20default_transaction_read_only%3Don");
  EXPECT_EQ(ReadOnlyConninfo("postgresql://u@db/simcov?sslmode=disable"),
            "postgresql://u@db/simcov?sslmode=disable"
            "&options=-c%20default_transaction_read_only%3Don");
  EXPECT_EQ(ReadOnlyConninfo("dbname=x options='-c work_mem=8MB'"),
            "dbname=x options='-c work_mem=8MB'");
}

}  // namespace
}  // namespace simcov::dashboard
