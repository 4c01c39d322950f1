// End-to-end missions through every process: `simcov run` starts the world,
// perception, constellation and broker services and m agent processes on
// loopback, and the test checks the outcome against world truth.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "services/common/supervisor.h"
#include "tests/testing/run_command.h"

namespace simcov {
namespace {

struct Outcome {
  int exit_code = -1;
  nlohmann::json json;
  std::string raw;
};

Outcome RunSimcov(const std::string& args) {
  const std::string command = rpc::FindBinary("simcov") +
                              " run --json --no-store " + args + " 2>/dev/null";
  const testing::CommandResult run = testing::RunCommand(command);
  Outcome out;
  out.exit_code = run.exit_code;
  out.raw = run.out;
  try {
    out.json = nlohmann::json::parse(out.raw);
  } catch (const nlohmann::json::exception&) {
  }
  return out;
}

std::string Scenario(const std::string& name) {
  return std::string(SIMCOV_SOURCE_DIR) + "/scenarios/" + name;
}

// The drones end a mission themselves (every live drone reports done once
// its book shows every object covered); it is completed when the world's
// truth says every object is covered to --covered-fraction (0.99 by
// default) of its walls and roof.
void ExpectCompleted(const Outcome& out) {
  ASSERT_EQ(out.exit_code, 0) << out.raw;
  ASSERT_TRUE(out.json.is_object()) << out.raw;
  EXPECT_EQ(out.json.at("status").get<std::string>(), "completed");
  EXPECT_TRUE(out.json.at("completed").get<bool>());
  EXPECT_GE(out.json.at("coverage_fraction").get<double>(), 0.99);
  EXPECT_EQ(out.json.at("collisions").get<int>(), 0);
  EXPECT_DOUBLE_EQ(out.json.at("collision_s").get<double>(), 0);
  ASSERT_FALSE(out.json.at("agents_done_at_s").is_null()) << out.raw;
  EXPECT_DOUBLE_EQ(out.json.at("agents_done_at_s").get<double>(),
                   out.json.at("mission_time_s").get<double>());
  // δ on the true surfaces, and the plan's beside it.
  ASSERT_FALSE(out.json.at("mean_delta_px_per_m").is_null());
  ASSERT_FALSE(out.json.at("planned_delta_px_per_m").is_null());
  EXPECT_GT(out.json.at("mean_delta_px_per_m").get<double>(), 0);
  EXPECT_GT(out.json.at("planned_delta_px_per_m").get<double>(), 0);
  for (const auto& object : out.json.at("objects")) {
    EXPECT_FALSE(object.at("covered_at_s").is_null()) << object.dump();
    EXPECT_FALSE(object.at("detected_at_s").is_null()) << object.dump();
  }
}

struct Case {
  std::string scenario;
  int drones, k;
  std::string variant;
  std::string extra = "";  // more flags
  std::string label = "";  // test-name suffix
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.scenario << " m=" << c.drones << " k=" << c.k << " " << c.variant
      << " " << c.extra;
}

class Mission : public ::testing::TestWithParam<Case> {};

TEST_P(Mission, CompletesWithEveryObjectCoveredAndNoCollision) {
  const Case& c = GetParam();
  Outcome out = RunSimcov("--scenario " + Scenario(c.scenario + ".yaml") +
                          " --drones " + std::to_string(c.drones) + " --k " +
                          std::to_string(c.k) + " --variant " + c.variant +
                          " --seed 1 --max-sim-time 2400 " + c.extra);
  ExpectCompleted(out);
  EXPECT_EQ(out.json.at("k").get<int>(), c.k);
  EXPECT_EQ(out.json.at("variant").get<std::string>(), c.variant);
  EXPECT_EQ(out.json.at("drones").get<int>(), c.drones);
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  const Case& c = info.param;
  std::string name = c.scenario + "_" + c.variant + "_k" + std::to_string(c.k) +
                     "_m" + std::to_string(c.drones);
  if (!c.label.empty()) name += "_" + c.label;
  return name;
}

// Every variant on scenario A, k = 1, 2, 3.
INSTANTIATE_TEST_SUITE_P(
    ScenarioA, Mission,
    ::testing::Values(Case{"a", 4, 2, "AD"}, Case{"a", 4, 2, "OB"},
                      Case{"a", 4, 2, "SB"}, Case{"a", 4, 2, "FP"},
                      Case{"a", 4, 1, "AD"}, Case{"a", 6, 3, "AD"}),
    CaseName);

// Scenario B (six uneven blocks, one L-shaped, one near the area corner):
// every variant at k = 2, and k = 1 and k = 3 (m = 6: a block-1 viewpoint
// planned before block 6 was known lies at block 6's wall).
INSTANTIATE_TEST_SUITE_P(
    ScenarioB, Mission,
    ::testing::Values(Case{"b", 4, 2, "AD"}, Case{"b", 4, 2, "OB"},
                      Case{"b", 4, 2, "SB"}, Case{"b", 4, 2, "FP"},
                      Case{"b", 4, 1, "AD"}, Case{"b", 6, 3, "AD"}),
    CaseName);

// 30 % of the envelopes lost: leases, repeats and T_c still finish it.
INSTANTIATE_TEST_SUITE_P(Loss, Mission,
                         ::testing::Values(Case{"a", 4, 2, "AD", "--loss 0.3",
                                                "loss30"}),
                         CaseName);

// An object appearing at 120 s and drone 2 failing at 300 s; in FP its
// leader, left alone, gives its objects up to the other team's leader.
INSTANTIATE_TEST_SUITE_P(Events, Mission,
                         ::testing::Values(Case{"appearing", 4, 2, "AD"},
                                           Case{"appearing", 4, 2, "FP"}),
                         CaseName);

// The rest of the grid of every variant at k = 1-3 on both scenarios
// (m = 4; m = 6 for k = 3): `make e2e` (CTest label e2e_full).
INSTANTIATE_TEST_SUITE_P(
    FullGridA, Mission,
    ::testing::Values(Case{"a", 4, 1, "OB"}, Case{"a", 4, 1, "SB"},
                      Case{"a", 4, 1, "FP"}, Case{"a", 6, 3, "OB"},
                      Case{"a", 6, 3, "SB"}, Case{"a", 6, 3, "FP"}),
    CaseName);
INSTANTIATE_TEST_SUITE_P(
    FullGridB, Mission,
    ::testing::Values(Case{"b", 4, 1, "OB"}, Case{"b", 4, 1, "SB"},
                      Case{"b", 4, 1, "FP"}, Case{"b", 6, 3, "OB"},
                      Case{"b", 6, 3, "SB"}, Case{"b", 6, 3, "FP"}),
    CaseName);

// Scenes that stress navigation (scenarios/dense.yaml: seven buildings
// 14-30 m apart; poles.yaml: thin poles beside the walls; courtyard.yaml:
// an L-shaped block round a courtyard), eight drones: whatever the
// mission achieves in the time, no drone touches anything or comes within
// the 3 m separation of a peer or a surface.
class NavigationSafety : public ::testing::TestWithParam<std::string> {};

TEST_P(NavigationSafety, NoContactAndNoSeparationViolation) {
  Outcome out = RunSimcov("--scenario " + Scenario(GetParam() + ".yaml") +
                          " --drones 8 --k 2 --variant AD --seed 1"
                          " --max-sim-time 900");
  ASSERT_TRUE(out.json.is_object()) << out.raw;
  EXPECT_EQ(out.json.at("collisions").get<int>(), 0) << out.raw;
  EXPECT_DOUBLE_EQ(out.json.at("collision_s").get<double>(), 0);
  EXPECT_EQ(out.json.at("separation_violations").get<int>(), 0) << out.raw;
  EXPECT_EQ(out.json.at("object_distance_violations").get<int>(), 0) << out.raw;
  // The mission got somewhere: an object was found and planned.
  int ready = 0;
  for (const auto& object : out.json.at("objects")) {
    ready += !object.at("ready_at_s").is_null();
  }
  EXPECT_GE(ready, 1) << out.raw;
}

INSTANTIATE_TEST_SUITE_P(Scenes, NavigationSafety,
                         ::testing::Values("dense", "poles", "courtyard"));

TEST(MissionE2EDeterminism, SameSeedGivesTheSameMission) {
  const std::string args = "--scenario " + Scenario("a.yaml") +
                           " --drones 4 --k 2 --variant AD --seed 5"
                           " --max-sim-time 240";
  Outcome first = RunSimcov(args);
  Outcome second = RunSimcov(args);
  ASSERT_TRUE(first.json.is_object()) << first.raw;
  ASSERT_TRUE(second.json.is_object()) << second.raw;
  // CPU time of every started process (not part of the comparison).
  for (const char* group : {"world", "perception", "broker", "agents"}) {
    const auto& cpu = first.json.at("cpu").at(group);
    EXPECT_GT(cpu.at("user_s").get<double>() + cpu.at("system_s").get<double>(),
              0)
        << group;
  }
  EXPECT_GT(first.json.at("cpu").at("ms_per_sim_s").get<double>(), 0);
  for (auto* j : {&first.json, &second.json}) {
    for (const char* key : {"wall_time_s", "sim_speed_factor", "cpu", "uid",
                            "started_at", "ended_at", "id"}) {
      j->erase(key);
    }
  }
  EXPECT_EQ(first.json.dump(1), second.json.dump(1));
  // The mission really ran: every process took part and drones found
  // buildings of the scenario.
  EXPECT_EQ(first.json.at("drone_stats").size(), 4u);
  EXPECT_GT(first.json.at("messages").at("delivered").get<int>(), 0);
  EXPECT_DOUBLE_EQ(first.json.at("mission_time_s").get<double>(), 240);
  EXPECT_EQ(first.json.at("status").get<std::string>(), "time_limit");
  EXPECT_TRUE(first.json.at("agents_done_at_s").is_null());
  int detected = 0;
  for (const auto& object : first.json.at("objects")) {
    detected += !object.at("detected_at_s").is_null();
  }
  EXPECT_GE(detected, 1);
}

TEST(MissionE2EBadInput, BadFlagsExitWithCode2) {
  EXPECT_EQ(RunSimcov("--scenario " + Scenario("a.yaml") + " --k 9").exit_code,
            2);
  EXPECT_EQ(RunSimcov("--scenario " + Scenario("a.yaml") +
                      " --drones 3 --k 2 --variant FP")
                .exit_code,
            2);
  EXPECT_EQ(RunSimcov("--scenario /nonexistent.yaml").exit_code, 1);
}

}  // namespace
}  // namespace simcov
