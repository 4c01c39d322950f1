// Mission speed (issue target: sim_speed_factor >= 100 for scenario A,
// 8 drones, k = 2, AD, every service and agent in its own process, 2 cores).
//
//   bench_mission [--runs N] [--scenario FILE] [--drones M] [--k K]
//                 [--variant V] [--seed S] [--max-sim-time S]
//                 [--null-agents hold|perceive] [-- RUN FLAGS]
//
// Runs `simcov run ... --json --no-store` (the binary next to this one) N
// times with seeds S, S + 1, ... and prints, per run and as the median, the
// simulated and wall time, the speed factor and the CPU time of each process
// group with its share spent in the kernel. Flags after `--` go to
// `simcov run` unchanged (e.g. `-- --tick 0.2`).
//
// --null-agents runs the same services with bench_null_agent in place of
// simcov-agent: agents that hover and only keep the lockstep going (`hold`),
// or also ask Perceive for every depth frame (`perceive`). No mission
// completes then; it runs to --max-sim-time (default 300 s then). What it
// prints is the floor of the protocol: the speed no agent logic can beat.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "tests/testing/run_command.h"

namespace {

struct Flags {
  int runs = 1;
  std::string scenario = std::string(SIMCOV_SOURCE_DIR) + "/scenarios/a.yaml";
  int drones = 8;
  int k = 2;
  std::string variant = "AD";
  uint64_t seed = 1;
  double max_sim_time_s = 0;  // 0: 2400 s, or 300 s with --null-agents
  std::string null_agents;    // "", "hold" or "perceive"
  std::vector<std::string> run_flags;
};

[[noreturn]] void Usage(const std::string& why) {
  std::fprintf(stderr,
               "bench_mission: %s\nusage: bench_mission [--runs N] "
               "[--scenario FILE] [--drones M] [--k K] [--variant V] "
               "[--seed S] [--max-sim-time S] [--null-agents hold|perceive] "
               "[-- SIMCOV RUN FLAGS]\n",
               why.c_str());
  std::exit(2);
}

Flags Parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--") {
      f.run_flags.assign(argv + i + 1, argv + argc);
      break;
    }
    if (i + 1 >= argc) Usage(flag + " needs a value");
    const std::string value = argv[++i];
    auto number = [&](auto* out) {
      if (!absl::SimpleAtoi(value, out) || *out < 1) {
        Usage(absl::StrCat(flag, " must be a positive integer, got '", value,
                           "'"));
      }
    };
    if (flag == "--runs") {
      number(&f.runs);
    } else if (flag == "--drones") {
      number(&f.drones);
    } else if (flag == "--k") {
      number(&f.k);
    } else if (flag == "--seed") {
      number(&f.seed);
    } else if (flag == "--scenario") {
      f.scenario = value;
    } else if (flag == "--variant") {
      f.variant = value;
    } else if (flag == "--max-sim-time") {
      if (!absl::SimpleAtod(value, &f.max_sim_time_s) ||
          !(f.max_sim_time_s > 0)) {
        Usage(absl::StrCat("--max-sim-time must be > 0 seconds, got '", value,
                           "'"));
      }
    } else if (flag == "--null-agents") {
      if (value != "hold" && value != "perceive") {
        Usage(absl::StrCat("--null-agents must be hold or perceive, got '",
                           value, "'"));
      }
      f.null_agents = value;
    } else {
      Usage(absl::StrCat("unknown flag ", flag));
    }
  }
  if (f.max_sim_time_s == 0)
    f.max_sim_time_s = f.null_agents.empty() ? 2400 : 300;
  return f;
}

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::filesystem::path BinDir() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : self.parent_path();
}

std::string SimcovBinary() {
  const std::filesystem::path dir = BinDir();
  return dir.empty() ? "simcov" : (dir / "simcov").string();
}

// A directory where simcov run finds the real services and
// bench_null_agent as simcov-agent ($SIMCOV_BIN_DIR comes first).
std::filesystem::path NullAgentBinDir() {
  return std::filesystem::temp_directory_path() /
         absl::StrCat("simcov-null-agents-", getpid());
}

std::string MakeNullAgentBinDir() {
  namespace fs = std::filesystem;
  const fs::path dir = NullAgentBinDir();
  fs::create_directories(dir);
  for (const char* service : {"simcov-world", "simcov-perception",
                              "simcov-constellation", "simcov-broker"}) {
    fs::remove(dir / service);
    fs::create_symlink(BinDir() / service, dir / service);
  }
  fs::remove(dir / "simcov-agent");
  fs::create_symlink(BinDir() / "bench_null_agent", dir / "simcov-agent");
  return dir.string();
}

nlohmann::json RunOnce(const Flags& f, uint64_t seed) {
  std::string command;
  if (!f.null_agents.empty()) {
    static const std::string bin_dir = MakeNullAgentBinDir();
    command = absl::StrCat("SIMCOV_BIN_DIR=", Quote(bin_dir),
                           " SIMCOV_NULL_AGENT=", f.null_agents, " ");
  }
  absl::StrAppend(&command, Quote(SimcovBinary()), " run --scenario ",
                  Quote(f.scenario), " --drones ", f.drones, " --k ", f.k,
                  " --variant ", Quote(f.variant), " --seed ", seed,
                  " --max-sim-time ", f.max_sim_time_s, " --json --no-store");
  for (const std::string& flag : f.run_flags) {
    absl::StrAppend(&command, " ", Quote(flag));
  }
  const std::string out = simcov::testing::RunCommand(command).out;
  nlohmann::json json = nlohmann::json::parse(out, nullptr, false);
  if (!json.is_object() || !json.contains("cpu")) {
    std::fprintf(stderr, "bench_mission: no JSON result from: %s\n%s\n",
                 command.c_str(), out.c_str());
    std::exit(1);
  }
  return json;
}

double Cpu(const nlohmann::json& cpu, const std::string& group) {
  return cpu.at(group).at("user_s").get<double>() +
         cpu.at(group).at("system_s").get<double>();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  const Flags f = Parse(argc, argv);
  const std::vector<std::string> groups = {"world", "perception", "broker",
                                           "agents", "constellation"};
  std::printf(
      "bench_mission: %s, m = %d, k = %d, %s, %d run(s), %ld cores%s%s%s\n",
      std::filesystem::path(f.scenario).filename().c_str(), f.drones, f.k,
      f.variant.c_str(), f.runs, sysconf(_SC_NPROCESSORS_ONLN),
      f.null_agents.empty()
          ? ""
          : absl::StrCat(", null agents (", f.null_agents, ")").c_str(),
      f.run_flags.empty() ? "" : ", simcov run flags: ",
      absl::StrJoin(f.run_flags, " ").c_str());
  std::printf("%4s %9s %8s %8s %9s", "seed", "mission", "wall", "speed",
              "done");
  for (const std::string& g : groups) std::printf(" %13s", g.c_str());
  std::printf(" %10s %7s\n", "CPU ms/s", "kernel");
  std::vector<double> speed, per_sim_s;
  for (int run = 0; run < f.runs; ++run) {
    const uint64_t seed = f.seed + run;
    const nlohmann::json r = RunOnce(f, seed);
    const nlohmann::json& cpu = r.at("cpu");
    double system = 0;
    for (const std::string& g : groups) {
      system += cpu.at(g).at("system_s").get<double>();
    }
    const double total = cpu.at("total").get<double>();
    std::printf(
        "%4lu %8.1fs %7.1fs %7.1fx %9s", static_cast<unsigned long>(seed),
        r.at("mission_time_s").get<double>(), r.at("wall_time_s").get<double>(),
        r.at("sim_speed_factor").get<double>(),
        r.at("completed").get<bool>() ? "completed" : "not");
    for (const std::string& g : groups) std::printf(" %12.1fs", Cpu(cpu, g));
    std::printf(" %10.1f %6.0f%%\n", cpu.at("ms_per_sim_s").get<double>(),
                total > 0 ? 100 * system / total : 0);
    std::fflush(stdout);
    speed.push_back(r.at("sim_speed_factor").get<double>());
    per_sim_s.push_back(cpu.at("ms_per_sim_s").get<double>());
  }
  if (!f.null_agents.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(NullAgentBinDir(), ec);
  }
  const double median_speed = Median(speed);
  std::printf(
      "median sim_speed_factor %.1fx real time (floor 100x: %s), median CPU "
      "%.1f ms per simulated second\n",
      median_speed, median_speed >= 100 ? "met" : "NOT met", Median(per_sim_s));
  return 0;
}
