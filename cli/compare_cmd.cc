#include "cli/compare_cmd.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "cli/study/compare.h"
#include "storage/open_store.h"

namespace simcov::cli {
namespace {

struct CompareFlags {
  std::string study, baseline, db;
  bool json = false;
};

int Compare(const CompareFlags& f) {
  if (f.study == f.baseline) {
    std::fprintf(stderr,
                 "simcov compare: --study and --baseline must differ, both "
                 "are '%s'\n",
                 f.study.c_str());
    return 2;
  }
  absl::StatusOr<std::unique_ptr<storage::Store>> store =
      storage::OpenStore(f.db);
  if (!store.ok()) {
    std::fprintf(stderr, "simcov compare: %s\n",
                 std::string(store.status().message()).c_str());
    return 1;
  }
  auto load = [&](const std::string& name, const char* flag)
      -> absl::StatusOr<std::vector<storage::MissionSummary>> {
    auto missions = study::LoadStudyMissions(**store, name);
    if (!missions.ok()) {
      return absl::Status(
          missions.status().code(),
          std::string(flag) + ": " + std::string(missions.status().message()));
    }
    return missions;
  };
  auto baseline = load(f.baseline, "--baseline");
  auto next = baseline.ok() ? load(f.study, "--study") : baseline;
  absl::StatusOr<study::Comparison> c =
      next.ok() ? study::Compare(f.baseline, *baseline, f.study, *next)
                : absl::StatusOr<study::Comparison>(next.status());
  if (!c.ok()) {
    std::fprintf(stderr, "simcov compare: %s\n",
                 std::string(c.status().message()).c_str());
    return 1;
  }
  const std::string text =
      f.json ? study::ComparisonJson(*c) + "\n" : study::FormatComparison(*c);
  std::fputs(text.c_str(), stdout);
  return 0;
}

}  // namespace

void AddCompareCommand(CLI::App& app) {
  auto flags = std::make_shared<CompareFlags>();
  CLI::App* compare = app.add_subcommand(
      "compare",
      "compare two studies run on the same seeds (sweep --seeds-of), mission "
      "by mission: completions, collisions, mission-time ratios");
  compare->add_option("--study", flags->study, "the study to compare")
      ->required();
  compare
      ->add_option("--baseline", flags->baseline,
                   "the study it is compared against")
      ->required();
  compare->add_flag("--json", flags->json, "print one JSON object");
  compare->add_option("--db", flags->db,
                      "PostgreSQL conninfo or URL (default: $SIMCOV_DB, else "
                      "the embedded cluster)");
  compare->callback([flags] { throw CLI::RuntimeError(Compare(*flags)); });
}

}  // namespace simcov::cli
