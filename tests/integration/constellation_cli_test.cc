// `simcov constellation`, the remote-request command: its JSON contract,
// the frame its angles are given in, determinism through a standalone
// server, and the exit codes on bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "services/common/supervisor.h"
#include "tests/testing/run_command.h"

namespace simcov {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

struct Outcome {
  int exit_code = -1;
  std::string out, err;
  nlohmann::json json;
};

Outcome RunConstellation(const std::string& args) {
  const fs::path err_file =
      fs::temp_directory_path() /
      ("constellation_cli_" + std::to_string(::getpid()) + ".err");
  const std::string command = rpc::FindBinary("simcov") + " constellation " +
                              args + " 2>" + err_file.string();
  const testing::CommandResult run = testing::RunCommand(command);
  Outcome o;
  o.exit_code = run.exit_code;
  o.out = run.out;
  std::ifstream err(err_file);
  o.err.assign(std::istreambuf_iterator<char>(err), {});
  fs::remove(err_file);
  try {
    o.json = nlohmann::json::parse(o.out);
  } catch (const nlohmann::json::exception&) {
  }
  return o;
}

class ConstellationCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("constellation_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    Write("box.yaml",
          "id: block-1\n"
          "box: {center_m: [60, -40], size_m: [20, 12], height_m: 18, "
          "yaw_deg: 15}\n");
    Write("l.yaml",
          "id: ell\n"
          "footprint_m: [[0, 0], [24, 0], [24, 10], [10, 10], [10, 20], "
          "[0, 20]]\n"
          "height_m: 12\n");
    Write("bad.yaml",
          "id: flat\nbox: {center_m: [0, 0], size_m: [0, 5], "
          "height_m: 10}\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::string Path(const std::string& name) const {
    return (dir_ / name).string();
  }

  fs::path dir_;
};

// Drops the one wall-clock field so two answers can be compared whole.
nlohmann::json WithoutTiming(nlohmann::json j) {
  j.erase("compute_ms");
  return j;
}

TEST_F(ConstellationCliTest, JsonCarriesTheContractKeysAndWorldFrameAngles) {
  const Outcome o =
      RunConstellation("--object " + Path("box.yaml") + " --k 2 --json");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  ASSERT_TRUE(o.json.is_object()) << o.out;
  for (const char* key :
       {"delta_px_per_m", "j_mo", "j_nc", "j_cq", "partitions", "compute_ms"}) {
    EXPECT_TRUE(o.json.contains(key)) << key;
  }
  EXPECT_GT(o.json.at("delta_px_per_m").get<double>(), 0);
  const double centre_x = 60, centre_y = -40;
  int walls = 0, roofs = 0, corners = 0;
  for (const auto& p : o.json.at("partitions")) {
    const std::string kind = p.at("kind");
    walls += kind == "wall";
    roofs += kind == "roof";
    corners += kind == "corner";
    ASSERT_TRUE(kind == "wall" || kind == "roof" || kind == "corner") << kind;
    EXPECT_TRUE(p.at("surface").is_number_integer());
    ASSERT_EQ(p.at("status"), "feasible") << p.dump();
    ASSERT_EQ(p.at("corners_m").size(), 4u);
    for (const auto& c : p.at("corners_m")) {
      ASSERT_EQ(c.size(), 3u);
      EXPECT_GE(c[2].get<double>(), -1e-9);  // z up from the ground
      EXPECT_LE(c[2].get<double>(), 18 + 1e-9);
    }
    for (const char* key :
         {"depth_error", "matching_error", "additional_area_m2"}) {
      EXPECT_TRUE(p.at(key).is_number()) << key;
    }
    ASSERT_EQ(p.at("viewpoints").size(), 2u) << p.dump();
    for (const auto& v : p.at("viewpoints")) {
      const auto& at = v.at("position_m");
      const double yaw = v.at("yaw_deg").get<double>() * kPi / 180;
      const double pitch = v.at("pitch_deg").get<double>() * kPi / 180;
      // yaw counter-clockwise from +x: the camera heads towards the
      // building it photographs.
      const double to_x = centre_x - at[0].get<double>();
      const double to_y = centre_y - at[1].get<double>();
      EXPECT_GT(std::cos(yaw) * to_x + std::sin(yaw) * to_y, 0) << v.dump();
      EXPECT_GE(at[2].get<double>(), 0);
      // pitch positive up: a camera above the roof looks down.
      if (kind == "roof") {
        EXPECT_LT(pitch, 0) << v.dump();
      }
      EXPECT_LE(std::abs(pitch), kPi / 2 + 1e-9);
    }
  }
  EXPECT_GT(walls, 0);
  EXPECT_GT(roofs, 0);
  EXPECT_GT(corners, 0);
}

TEST_F(ConstellationCliTest, StandaloneServerGivesTheSameAnswerForTheSameSeed) {
  rpc::Supervisor supervisor;
  rpc::ChildSpec spec;
  spec.name = "constellation";
  spec.binary = "simcov-constellation";
  absl::StatusOr<std::string> address = supervisor.Start(spec);
  ASSERT_TRUE(address.ok()) << address.status();
  const std::string args =
      "--object " + Path("l.yaml") + " --k 3 --seed 7 --json";
  const Outcome remote = RunConstellation("--server " + *address + " " + args);
  const Outcome again = RunConstellation("--server " + *address + " " + args);
  const Outcome local = RunConstellation(args);
  const Outcome other =
      RunConstellation("--server " + *address + " --object " + Path("l.yaml") +
                       " --k 3 --seed 8 --json");
  supervisor.StopAll();
  ASSERT_EQ(remote.exit_code, 0) << remote.err;
  ASSERT_EQ(local.exit_code, 0) << local.err;
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_EQ(WithoutTiming(remote.json), WithoutTiming(again.json));
  EXPECT_EQ(WithoutTiming(remote.json), WithoutTiming(local.json));
  for (const auto& p : other.json.at("partitions")) {
    EXPECT_EQ(p.at("status"), "feasible") << p.dump();
    EXPECT_EQ(p.at("viewpoints").size(), 3u);
  }
}

TEST_F(ConstellationCliTest, BadInputExitsWithTwoAndNamesTheField) {
  const Outcome k = RunConstellation("--object " + Path("box.yaml") + " --k 9");
  EXPECT_EQ(k.exit_code, 2);
  EXPECT_NE(k.err.find("k must be in 1..8, got 9"), std::string::npos) << k.err;
  EXPECT_TRUE(k.out.empty()) << k.out;

  const Outcome size = RunConstellation("--object " + Path("bad.yaml"));
  EXPECT_EQ(size.exit_code, 2);
  EXPECT_NE(size.err.find("size_m"), std::string::npos) << size.err;
  EXPECT_NE(size.err.find("bad.yaml"), std::string::npos) << size.err;

  const Outcome missing = RunConstellation("--object " + Path("none.yaml"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.yaml"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace simcov
