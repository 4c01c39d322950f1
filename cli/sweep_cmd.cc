#include "cli/sweep_cmd.h"

#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "cli/mission.h"
#include "cli/study/sweep.h"
#include "storage/open_store.h"
#include "storage/spool.h"
#include "world/scenario.h"

namespace simcov::cli {
namespace {

struct SweepFlags {
  std::vector<std::string> scenarios = {"a", "b"};
  std::vector<std::string> variants = {"AD", "OB", "SB", "FP"};
  std::vector<int> ks = {1, 2, 3};
  std::vector<int> drones = {2, 4, 6, 8};
  int runs = 10;
  int jobs = 1;
  std::string study;
  std::string seeds_of;  // study whose seeds to use; "" = the study's own
  std::string db;
  double max_sim_time_s = MissionOptions().max_sim_time_s;
  std::string log_level = MissionOptions().log_level;
  bool dry_run = false;
};

std::atomic<bool> g_stop{false};
std::atomic<int> g_interrupts{0};

void OnInterrupt(int) {
  if (g_interrupts.fetch_add(1) == 0) {
    g_stop.store(true);
    constexpr char kMessage[] =
        "\nsimcov sweep: stopping after the missions in flight (Ctrl-C again "
        "to abort now)\n";
    (void)!write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
    return;
  }
  signal(SIGINT, SIG_DFL);
  raise(SIGINT);
}

int Fail(const std::string& message, int code = 2) {
  std::fprintf(stderr, "simcov sweep: %s\n", message.c_str());
  return code;
}

int Sweep(const SweepFlags& f) {
  study::SweepGrid grid;
  for (const std::string& entry : f.scenarios) {
    absl::StatusOr<std::string> path =
        study::ResolveScenarioPath(entry, study::DefaultScenarioDir());
    if (!path.ok()) return Fail(std::string(path.status().message()));
    absl::StatusOr<world::ScenarioSpec> spec = world::LoadScenarioFile(*path);
    if (!spec.ok()) return Fail(std::string(spec.status().message()));
    grid.scenarios.push_back({*path, spec->name});
  }
  for (const std::string& v : f.variants) {
    absl::StatusOr<storage::Variant> variant = storage::ParseVariant(v);
    if (!variant.ok()) {
      return Fail(absl::StrCat("--variants: ", variant.status().message()));
    }
    grid.variants.push_back(*variant);
  }
  grid.ks = f.ks;
  grid.drones = f.drones;
  grid.runs = f.runs;
  if (absl::Status s = grid.Validate(); !s.ok()) {
    return Fail(std::string(s.message()));
  }
  if (f.jobs < 1 || f.jobs > 64) {
    return Fail(absl::StrCat("--jobs must be in 1..64, got ", f.jobs));
  }
  MissionOptions base;
  base.max_sim_time_s = f.max_sim_time_s;
  base.log_level = f.log_level;
  const std::string study_name =
      !f.study.empty()
          ? f.study
          : absl::StrCat(study::DefaultStudyName(grid),
                         f.seeds_of.empty() ? "" : "-seeds-", f.seeds_of);
  absl::StatusOr<study::SweepPlan> plan =
      study::PlanSweep(grid, study_name, f.seeds_of);
  if (!plan.ok()) return Fail(std::string(plan.status().message()));

  std::fprintf(stderr, "study %s: %d cells x %d runs = %zu missions\n",
               study_name.c_str(), plan->cells, grid.runs, plan->runs.size());
  for (const study::SkippedCell& s : plan->skipped) {
    std::fprintf(stderr, "  skipped %s %s k=%d m=%d: %s\n", s.scenario.c_str(),
                 std::string(storage::VariantName(s.variant)).c_str(), s.k,
                 s.drones, s.reason.c_str());
  }
  if (f.dry_run) {
    for (const study::SweepRun& r : plan->runs) {
      std::printf("%s  seed %llu  %s\n", r.Label().c_str(),
                  static_cast<unsigned long long>(r.seed),
                  r.scenario.path.c_str());
    }
    return 0;
  }

  absl::StatusOr<std::unique_ptr<storage::Store>> store =
      storage::OpenStore(f.db);
  if (!store.ok()) {
    return Fail(absl::StrCat("cannot reach the database (needed to resume): ",
                             store.status().message()),
                1);
  }
  storage::Store* db = store->get();

  study::SweepHooks hooks;
  hooks.has_run = [&](const storage::RunKey& key) {
    return db->HasRun(study_name, key);
  };
  hooks.run = [&](const study::SweepRun& run) {
    MissionOptions o = base;
    o.scenario_path = run.scenario.path;
    o.drones = run.drones;
    o.k = run.k;
    o.variant = std::string(storage::VariantName(run.variant));
    o.seed = run.seed;
    o.study = study_name;
    o.run_index = run.run_index;
    return RunMission(o);
  };
  hooks.save = [&](const storage::MissionRecord& record)
      -> absl::StatusOr<storage::SaveOutcome> {
    storage::SaveOutcome outcome;
    absl::StatusOr<storage::SaveResult> saved = db->SaveMission(record);
    if (saved.ok()) {
      outcome.mission_id = saved->id;
      return outcome;
    }
    if (absl::IsInvalidArgument(saved.status())) {
      return storage::KeepRejectedMission(record, storage::SpoolDir(),
                                          saved.status());
    }
    outcome.store_error = saved.status();
    absl::StatusOr<std::string> path =
        storage::SpoolMission(record, storage::SpoolDir());
    if (!path.ok()) return path.status();
    outcome.spool_path = *path;
    return outcome;
  };
  const bool tty = isatty(STDERR_FILENO);
  hooks.on_progress = [tty](const study::SweepProgress& p,
                            const study::RunEvent* e) {
    if (tty) {
      std::fprintf(stderr, "\r\033[K");
      if (e != nullptr && (!e->ok || !e->message.empty())) {
        std::fprintf(stderr, "%s: %s %s\n", e->run->Label().c_str(),
                     e->status.c_str(), e->message.c_str());
      }
      std::fprintf(stderr, "%s", study::FormatProgressBar(p).c_str());
      std::fflush(stderr);
      return;
    }
    if (e == nullptr) return;
    std::fprintf(stderr, "[%d/%d] %s: %s", p.done + p.failed, p.to_run,
                 e->run->Label().c_str(), e->status.c_str());
    if (e->ok) {
      std::fprintf(stderr, " %.1f s (wall %.1f s)", e->mission_time_s,
                   e->wall_time_s);
    }
    if (!e->message.empty()) std::fprintf(stderr, " %s", e->message.c_str());
    std::fprintf(stderr, "  ETA %s\n",
                 p.eta_s ? study::FormatDuration(*p.eta_s).c_str() : "?");
  };

  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  struct sigaction previous {};
  sigaction(SIGINT, &action, &previous);
  absl::StatusOr<study::SweepOutcome> outcome =
      study::RunSweep(*plan, study_name, f.jobs, hooks, &g_stop);
  sigaction(SIGINT, &previous, nullptr);
  if (tty) std::fprintf(stderr, "\n");
  if (!outcome.ok()) return Fail(std::string(outcome.status().message()), 1);

  const study::SweepProgress& p = outcome->progress;
  std::printf(
      "study %s: %d of %d missions stored before, %d run now (%d not "
      "completed, %d spooled), %d failed, in %s%s\n",
      study_name.c_str(), p.already_stored, p.total, p.done, p.not_completed,
      p.spooled, p.failed, study::FormatDuration(p.elapsed_s).c_str(),
      outcome->interrupted ? "; interrupted: run the same command to resume"
                           : "");
  for (const std::string& failure : outcome->failures) {
    std::printf("  failed: %s\n", failure.c_str());
  }
  if (!outcome->interrupted && p.failed == 0) {
    std::printf("report: simcov report --study %s --out DIR\n",
                study_name.c_str());
  }
  if (outcome->interrupted) return 130;
  return p.failed > 0 ? 1 : 0;
}

}  // namespace

void AddSweepCommand(CLI::App& app) {
  auto flags = std::make_shared<SweepFlags>();
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "run the study grid (scenarios x variants x k x m x runs) under one "
      "study; resumes what is already stored");
  sweep
      ->add_option("--scenarios", flags->scenarios,
                   "scenario names (a -> scenarios/a.yaml) or files")
      ->delimiter(',')
      ->capture_default_str();
  sweep->add_option("--variants", flags->variants, "AD, OB, SB, FP")
      ->delimiter(',')
      ->capture_default_str();
  sweep->add_option("--k", flags->ks, "views per constellation")
      ->delimiter(',')
      ->capture_default_str();
  sweep->add_option("--drones", flags->drones, "numbers of drones m")
      ->delimiter(',')
      ->capture_default_str();
  sweep->add_option("--runs", flags->runs, "runs per cell")
      ->capture_default_str();
  sweep->add_option("--jobs", flags->jobs, "missions run at once")
      ->capture_default_str();
  sweep->add_option("--study", flags->study,
                    "study name (default: derived from the grid, so the same "
                    "command resumes)");
  sweep->add_option("--seeds-of", flags->seeds_of,
                    "use the seeds of this study's runs (pairs two studies "
                    "run by run; default: the study's own)");
  sweep->add_option("--db", flags->db,
                    "PostgreSQL conninfo or URL (default: $SIMCOV_DB, else "
                    "the embedded cluster)");
  sweep
      ->add_option("--max-sim-time", flags->max_sim_time_s,
                   "simulated-time limit per mission, seconds")
      ->capture_default_str();
  sweep
      ->add_option("--log-level", flags->log_level,
                   "log level of the started processes")
      ->capture_default_str();
  sweep->add_flag("--dry-run", flags->dry_run,
                  "print the missions of the plan and exit");
  sweep->callback([flags] { throw CLI::RuntimeError(Sweep(*flags)); });
}

}  // namespace simcov::cli
