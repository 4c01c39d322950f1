#include "cli/run_cmd.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "cli/mission.h"
#include "storage/mission_json.h"
#include "storage/open_store.h"

namespace simcov::cli {
namespace {

struct RunFlags {
  MissionOptions mission;
  bool json = false;
  bool no_store = false;
  std::string db;
};

int Run(const RunFlags& flags) {
  MissionOptions options = flags.mission;
  if (absl::Status s = options.Validate(); !s.ok()) {
    std::fprintf(stderr, "simcov run: %s\n", std::string(s.message()).c_str());
    return 2;
  }
  const bool tty = isatty(STDERR_FILENO);
  if (tty && !flags.json) {
    options.progress = [](double sim_s, double coverage) {
      std::fprintf(stderr, "\r  t = %7.1f s  coverage %5.1f %%", sim_s,
                   100 * coverage);
      std::fflush(stderr);
    };
  }
  std::vector<rpc::ChildUsage> cpu;
  options.cpu_usage = &cpu;
  absl::StatusOr<storage::MissionRecord> record = RunMission(options);
  if (tty && !flags.json) std::fprintf(stderr, "\r%60s\r", "");
  if (!record.ok()) {
    std::fprintf(stderr, "simcov run: %s\n",
                 std::string(record.status().message()).c_str());
    return absl::IsInvalidArgument(record.status()) ? 2 : 1;
  }
  std::string stored;
  if (!flags.no_store) {
    absl::StatusOr<storage::SaveOutcome> saved =
        storage::SaveOrSpool(flags.db, *record);
    if (!saved.ok()) {
      std::fprintf(stderr, "simcov run: cannot store the mission: %s\n",
                   std::string(saved.status().message()).c_str());
      return 1;
    }
    if (saved->mission_id) {
      record->id = *saved->mission_id;
      stored = "stored as mission " + std::to_string(*saved->mission_id);
    } else {
      stored = "database unavailable (" +
               std::string(saved->store_error.message()) + "); spooled to " +
               saved->spool_path;
    }
  }
  if (flags.json) {
    nlohmann::json json =
        storage::ToJson(*record, storage::JsonDetail::kSummary);
    json["cpu"] = CpuJson(cpu, record->mission_time_s);
    std::printf("%s\n", json.dump().c_str());
  } else {
    std::printf("%s", FormatSummary(*record).c_str());
    std::printf("\n%s", FormatCpu(cpu, record->mission_time_s).c_str());
  }
  if (!stored.empty()) std::fprintf(stderr, "%s\n", stored.c_str());
  return record->completed ? 0 : 1;
}

}  // namespace

void AddRunCommand(CLI::App& app) {
  auto flags = std::make_shared<RunFlags>();
  MissionOptions& m = flags->mission;
  CLI::App* run = app.add_subcommand(
      "run",
      "run one mission: start every service and m agents, run to the end");
  run->add_option("--scenario", m.scenario_path, "scenario YAML file")
      ->required();
  run->add_option("--drones", m.drones, "m, number of drones")
      ->capture_default_str();
  run->add_option("--k", m.k, "views per constellation (1..8)")
      ->capture_default_str();
  run->add_option("--variant", m.variant, "AD, OB, SB or FP")
      ->capture_default_str();
  run->add_option("--seed", m.seed, "mission seed")->capture_default_str();
  run->add_option("--loss", m.loss, "broker loss probability (0..0.9)")
      ->capture_default_str();
  run->add_option("--latency-ticks", m.latency_ticks,
                  "broker delivery latency, ticks (>= 1)")
      ->capture_default_str();
  run->add_option("--comm-range", m.comm_range_m,
                  "communication range, metres (0 = unlimited)")
      ->capture_default_str();
  run->add_option("--max-sim-time", m.max_sim_time_s,
                  "simulated-time limit, seconds")
      ->capture_default_str();
  run->add_option("--tick", m.tick_s, "world tick (control period), seconds")
      ->capture_default_str();
  run->add_option("--covered-fraction", m.covered_fraction,
                  "an object is covered once this fraction of its surface "
                  "was captured (0..1]")
      ->capture_default_str();
  run->add_option("--end", m.end,
                  "covered (all objects covered) or explored (and the area "
                  "explored)")
      ->capture_default_str();
  run->add_option("--realtime", m.realtime,
                  "pace: 0 = as fast as possible, 1 = real time (demos)")
      ->capture_default_str();
  run->add_option("--world", m.world_address, "running world HOST:PORT");
  run->add_option("--perception", m.perception_address,
                  "running perception HOST:PORT");
  run->add_option("--constellation", m.constellation_address,
                  "running constellation HOST:PORT");
  run->add_option("--broker", m.broker_address, "running broker HOST:PORT");
  run->add_option("--log-dir", m.log_dir, "where service and agent logs go");
  run->add_option("--log-level", m.log_level,
                  "log level of the started processes")
      ->capture_default_str();
  run->add_flag("--json", flags->json, "print one JSON object");
  run->add_option("--db", flags->db,
                  "PostgreSQL conninfo or URL (default: $SIMCOV_DB, else the "
                  "embedded cluster)");
  run->add_flag("--no-store", flags->no_store, "do not store the mission");
  run->callback([flags] { throw CLI::RuntimeError(Run(*flags)); });
}

}  // namespace simcov::cli
