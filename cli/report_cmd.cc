#include "cli/report_cmd.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "cli/study/report.h"
#include "storage/open_store.h"

namespace simcov::cli {
namespace {

struct ReportFlags {
  study::ReportOptions report;
  std::string db;
};

int Report(const ReportFlags& f) {
  if (absl::Status s = f.report.Validate(); !s.ok()) {
    std::fprintf(stderr, "simcov report: %s\n",
                 std::string(s.message()).c_str());
    return 2;
  }
  absl::StatusOr<std::unique_ptr<storage::Store>> store =
      storage::OpenStore(f.db);
  if (!store.ok()) {
    std::fprintf(stderr, "simcov report: %s\n",
                 std::string(store.status().message()).c_str());
    return 1;
  }
  absl::StatusOr<study::StudyData> data =
      study::LoadStudyData(**store, f.report);
  if (!data.ok()) {
    std::string known;
    if (absl::IsNotFound(data.status())) {
      if (auto studies = (*store)->ListStudies(); studies.ok()) {
        std::vector<std::string> names;
        for (const auto& s : *studies) names.push_back(s.name);
        known =
            names.empty()
                ? " (no studies stored)"
                : absl::StrCat(" (known: ", absl::StrJoin(names, ", "), ")");
      }
    }
    std::fprintf(stderr, "simcov report: %s%s\n",
                 std::string(data.status().message()).c_str(), known.c_str());
    return 1;
  }
  absl::StatusOr<std::vector<std::string>> written =
      study::WriteReport(*data, f.report);
  if (!written.ok()) {
    std::fprintf(stderr, "simcov report: %s\n",
                 std::string(written.status().message()).c_str());
    return 1;
  }
  std::printf("study %s: %zu missions\n", f.report.study.c_str(),
              data->missions.size());
  for (const study::ClaimResult& c : study::EvaluateClaims(*data, f.report)) {
    std::printf("  claim %-3s %-16s %s\n", c.id.c_str(),
                study::VerdictName(c.verdict).c_str(), c.claim.c_str());
  }
  for (const std::string& path : *written)
    std::printf("wrote %s\n", path.c_str());
  return 0;
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto flags = std::make_shared<ReportFlags>();
  study::ReportOptions& r = flags->report;
  CLI::App* report = app.add_subcommand(
      "report",
      "CSV tables, SVG figures (Fig. 6, 7) and report.md with a verdict per "
      "claim of the paper, for one study");
  report->add_option("--study", r.study, "study name")->required();
  report->add_option("--out", r.out_dir, "output folder (created)")->required();
  report->add_option("--db", flags->db,
                     "PostgreSQL conninfo or URL (default: $SIMCOV_DB, else "
                     "the embedded cluster)");
  report
      ->add_option("--scenario-a", r.scenario_a,
                   "scenario name standing for the paper's scenario A")
      ->capture_default_str();
  report
      ->add_option("--scenario-b", r.scenario_b,
                   "scenario name standing for the paper's scenario B")
      ->capture_default_str();
  report->callback([flags] { throw CLI::RuntimeError(Report(*flags)); });
}

}  // namespace simcov::cli
