// Starts a real server binary on 127.0.0.1:0 and checks the bootstrap
// contract: one "listening on" line, health SERVING, reflection lists the
// services, SIGTERM gives a clean exit 0 within 2 s.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <set>
#include <string>
#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"
#include "services/common/client.h"
#include "services/common/supervisor.h"
#include "testing/reflection_client.grpc.pb.h"

namespace simcov::rpc {
namespace {

struct Spawned {
  pid_t pid = 0;
  std::string address;
  std::string stdout_text;
};

// fork/exec by hand so the test checks the binary's own contract rather than
// the supervisor's reading of it.
Spawned SpawnTestd(const std::string& out_path) {
  Spawned s;
  const std::string binary = FindBinary("simcov-testd");
  s.pid = fork();
  if (s.pid == 0) {
    int fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    execl(binary.c_str(), binary.c_str(), "--listen", "127.0.0.1:0",
          "--log-level", "warn", static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto give_up =
      std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < give_up) {
    std::ifstream in(out_path);
    std::string line;
    if (std::getline(in, line) && in.good()) {
      s.stdout_text = line;
      const std::string prefix = "listening on ";
      if (line.rfind(prefix, 0) == 0) s.address = line.substr(prefix.size());
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return s;
}

TEST(Server, ListensHealthReflectionAndStopsOnSigterm) {
  const std::string out_path = ::testing::TempDir() + "/server_test_" +
                               std::to_string(getpid()) + ".out";
  Spawned s = SpawnTestd(out_path);
  ASSERT_GT(s.pid, 0);
  ASSERT_FALSE(s.address.empty()) << "first stdout line: " << s.stdout_text;
  EXPECT_EQ(s.address.rfind("127.0.0.1:", 0), 0u) << s.address;
  const int port = std::stoi(s.address.substr(s.address.find(':') + 1));
  EXPECT_GT(port, 0);

  auto channel = MakeChannel(s.address);
  ASSERT_TRUE(WaitForServing(channel, std::chrono::seconds(5)).ok());
  {
    auto health = grpc::health::v1::Health::NewStub(channel);
    grpc::ClientContext context;
    grpc::health::v1::HealthCheckRequest request;
    grpc::health::v1::HealthCheckResponse response;
    ASSERT_TRUE(health->Check(&context, request, &response).ok());
    EXPECT_EQ(response.status(),
              grpc::health::v1::HealthCheckResponse::SERVING);
  }
  {
    auto reflection =
        grpc::reflection::v1alpha::ServerReflection::NewStub(channel);
    grpc::ClientContext context;
    SetDeadline(context, std::chrono::seconds(5));
    auto stream = reflection->ServerReflectionInfo(&context);
    grpc::reflection::v1alpha::ServerReflectionRequest request;
    request.set_list_services("*");
    ASSERT_TRUE(stream->Write(request));
    stream->WritesDone();
    grpc::reflection::v1alpha::ServerReflectionResponse response;
    ASSERT_TRUE(stream->Read(&response));
    std::set<std::string> names;
    for (const auto& service : response.list_services_response().service()) {
      names.insert(service.name());
    }
    EXPECT_TRUE(names.count("grpc.health.v1.Health"));
    EXPECT_TRUE(names.count("grpc.reflection.v1alpha.ServerReflection"));
    while (stream->Read(&response)) {
    }
    EXPECT_TRUE(stream->Finish().ok());
  }

  const auto sent = std::chrono::steady_clock::now();
  ASSERT_EQ(kill(s.pid, SIGTERM), 0);
  int status = 0;
  pid_t done = 0;
  while ((done = waitpid(s.pid, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() - sent < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(done, s.pid) << "server did not exit after SIGTERM";
  const auto took = std::chrono::steady_clock::now() - sent;
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_LT(took, std::chrono::seconds(2));

  // Exactly one line on stdout.
  std::ifstream in(out_path);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 1);
}

TEST(Server, BadListenAddressFailsWithExitCode1) {
  const std::string binary = FindBinary("simcov-testd");
  const pid_t pid = fork();
  if (pid == 0) {
    int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO);
    dup2(devnull, STDERR_FILENO);
    execl(binary.c_str(), binary.c_str(), "--listen", "127.0.0.1:99999",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
}

}  // namespace
}  // namespace simcov::rpc
