#include "cli/study/sweep.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <set>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace simcov::study {
namespace {

constexpr uint64_t kFnvOffset = 14695981039346656037ull;
constexpr uint64_t kFnvPrime = 1099511628211ull;

void FnvAdd(uint64_t& h, absl::string_view bytes) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= kFnvPrime;
  }
}

uint64_t SplitMix64Finalise(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

bool IsFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

template <class T>
bool HasRepeats(std::vector<T> values) {
  std::sort(values.begin(), values.end());
  return std::adjacent_find(values.begin(), values.end()) != values.end();
}

double SteadySeconds() {
  return std::chrono::duration<double>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Why a record does not belong to its run; empty when it does.
std::string Mismatch(const SweepRun& run, const std::string& study,
                     const storage::MissionRecord& r) {
  if (r.scenario != run.scenario.name) {
    return absl::StrCat("the world named the scenario '", r.scenario,
                        "', the sweep expected '", run.scenario.name, "'");
  }
  if (r.variant != run.variant || r.k != run.k || r.drones != run.drones) {
    return absl::StrCat("the record is ", storage::VariantName(r.variant),
                        " k=", r.k, " m=", r.drones, ", not the run's cell");
  }
  if (r.study != study || r.run_index != run.run_index || r.seed != run.seed) {
    return "the record's study, run index or seed differ from the run's";
  }
  return "";
}

}  // namespace

absl::Status SweepGrid::Validate() const {
  if (scenarios.empty()) {
    return absl::InvalidArgumentError("--scenarios must name at least one");
  }
  std::set<std::string> names;
  for (const ScenarioRef& s : scenarios) {
    if (s.name.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("scenario '", s.path, "' has an empty name"));
    }
    if (!names.insert(s.name).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("--scenarios names scenario '", s.name, "' twice"));
    }
  }
  if (variants.empty() || HasRepeats(variants)) {
    return absl::InvalidArgumentError(
        "--variants must list at least one of AD, OB, SB, FP, each once");
  }
  if (ks.empty() || HasRepeats(ks)) {
    return absl::InvalidArgumentError(
        "--k must list at least one value, each once");
  }
  for (int k : ks) {
    if (k < 1 || k > 8) {
      return absl::InvalidArgumentError(
          absl::StrCat("--k values must be in 1..8, got ", k));
    }
  }
  if (drones.empty() || HasRepeats(drones)) {
    return absl::InvalidArgumentError(
        "--drones must list at least one value, each once");
  }
  for (int m : drones) {
    if (m < 1 || m > 256) {
      return absl::InvalidArgumentError(
          absl::StrCat("--drones values must be in 1..256, got ", m));
    }
  }
  if (runs < 1 || runs > 10000) {
    return absl::InvalidArgumentError(
        absl::StrCat("--runs must be in 1..10000, got ", runs));
  }
  return absl::OkStatus();
}

storage::RunKey SweepRun::Key() const {
  return storage::RunKey{.scenario = scenario.name,
                         .variant = variant,
                         .k = k,
                         .drones = drones,
                         .run_index = run_index};
}

std::string SweepRun::Label() const {
  return absl::StrCat(scenario.name, " ", storage::VariantName(variant),
                      " k=", k, " m=", drones, " run ", run_index);
}

uint64_t DeriveSeed(const std::string& study, int run_index) {
  uint64_t h = kFnvOffset;
  FnvAdd(h, study);
  FnvAdd(h, absl::string_view("\0", 1));
  FnvAdd(h, absl::StrCat(run_index));
  return SplitMix64Finalise(h);
}

std::string DefaultStudyName(const SweepGrid& grid) {
  uint64_t h = kFnvOffset;
  for (const ScenarioRef& s : grid.scenarios) FnvAdd(h, s.name + ",");
  FnvAdd(h, ";");
  for (storage::Variant v : grid.variants) {
    FnvAdd(h, absl::StrCat(storage::VariantName(v), ","));
  }
  FnvAdd(h, ";");
  for (int k : grid.ks) FnvAdd(h, absl::StrCat(k, ","));
  FnvAdd(h, ";");
  for (int m : grid.drones) FnvAdd(h, absl::StrCat(m, ","));
  FnvAdd(h, absl::StrCat(";", grid.runs));
  return absl::StrFormat("sweep-%08x",
                         static_cast<uint32_t>(SplitMix64Finalise(h)));
}

absl::StatusOr<SweepPlan> PlanSweep(const SweepGrid& grid,
                                    const std::string& study,
                                    const std::string& seeds_of) {
  if (absl::Status s = grid.Validate(); !s.ok()) return s;
  if (study.empty()) {
    return absl::InvalidArgumentError("--study must not be empty");
  }
  std::vector<uint64_t> seeds;
  for (int i = 0; i < grid.runs; ++i) {
    seeds.push_back(DeriveSeed(seeds_of.empty() ? study : seeds_of, i));
  }
  SweepPlan plan;
  for (const ScenarioRef& scenario : grid.scenarios) {
    for (storage::Variant variant : grid.variants) {
      for (int k : grid.ks) {
        for (int m : grid.drones) {
          std::string reason;
          if (k > m) {
            reason = absl::StrCat("k = ", k, " > m = ", m);
          } else if (variant == storage::Variant::kFP && m % k != 0) {
            reason = absl::StrCat("FP needs m a multiple of k; m = ", m,
                                  ", k = ", k);
          }
          if (!reason.empty()) {
            plan.skipped.push_back({scenario.name, variant, k, m, reason});
            continue;
          }
          ++plan.cells;
          for (int i = 0; i < grid.runs; ++i) {
            plan.runs.push_back({scenario, variant, k, m, i, seeds[i]});
          }
        }
      }
    }
  }
  return plan;
}

absl::StatusOr<std::string> ResolveScenarioPath(
    const std::string& entry, const std::string& scenario_dir) {
  if (entry.empty()) {
    return absl::InvalidArgumentError("--scenarios has an empty entry");
  }
  if (IsFile(entry)) return entry;
  const bool bare = entry.find('/') == std::string::npos &&
                    entry.find('.') == std::string::npos;
  if (bare) {
    const std::string path =
        absl::StrCat(scenario_dir, "/", absl::AsciiStrToLower(entry), ".yaml");
    if (IsFile(path)) return path;
    return absl::NotFoundError(absl::StrCat("--scenarios: '", entry,
                                            "' is neither a file nor a "
                                            "scenario in ",
                                            scenario_dir, " (no ", path, ")"));
  }
  return absl::NotFoundError(
      absl::StrCat("--scenarios: no scenario file '", entry, "'"));
}

std::string DefaultScenarioDir() { return SIMCOV_DEFAULT_SCENARIO_DIR; }

absl::StatusOr<SweepOutcome> RunSweep(const SweepPlan& plan,
                                      const std::string& study, int jobs,
                                      const SweepHooks& hooks,
                                      const std::atomic<bool>* stop) {
  if (jobs < 1 || jobs > 64) {
    return absl::InvalidArgumentError(
        absl::StrCat("--jobs must be in 1..64, got ", jobs));
  }
  const auto now =
      hooks.now_s ? hooks.now_s : std::function<double()>(SteadySeconds);

  std::vector<const SweepRun*> pending;
  SweepOutcome outcome;
  SweepProgress& p = outcome.progress;
  p.total = static_cast<int>(plan.runs.size());
  for (const SweepRun& run : plan.runs) {
    absl::StatusOr<bool> has = hooks.has_run(run.Key());
    if (!has.ok()) {
      return absl::Status(has.status().code(),
                          absl::StrCat("cannot read which runs study '", study,
                                       "' holds: ", has.status().message()));
    }
    if (*has) {
      ++p.already_stored;
    } else {
      pending.push_back(&run);
    }
  }
  p.to_run = static_cast<int>(pending.size());

  std::mutex mu;
  std::condition_variable cv;
  size_t next = 0;
  int workers_left = std::min<int>(jobs, static_cast<int>(pending.size()));
  const double start = now();
  auto notify = [&](const RunEvent* event) {  // REQUIRES mu held
    p.elapsed_s = now() - start;
    const int finished = p.done + p.failed;
    const int remaining = p.to_run - finished;
    if (finished > 0 && p.elapsed_s > 0) {
      p.eta_s = remaining * p.elapsed_s / finished;
    }
    if (hooks.on_progress) hooks.on_progress(p, event);
  };
  auto stopped = [&] { return stop != nullptr && stop->load(); };

  auto worker = [&] {
    while (true) {
      const SweepRun* run = nullptr;
      {
        std::lock_guard lock(mu);
        if (next >= pending.size() || stopped()) break;
        run = pending[next++];
        ++p.running;
        notify(nullptr);
      }
      RunEvent event;
      event.run = run;
      absl::StatusOr<storage::MissionRecord> record = hooks.run(*run);
      bool discard = false;
      bool spooled = false;
      if (!record.ok()) {
        event.status = "error";
        event.message = std::string(record.status().message());
      } else if (std::string why = Mismatch(*run, study, *record);
                 !why.empty()) {
        event.status = "error";
        event.message = why;
      } else if (record->status == storage::MissionStatus::kFailed &&
                 stopped()) {
        discard = true;
        event.status = "interrupted";
        event.message = "interrupted; not stored, a resume runs it again";
      } else if (record->status == storage::MissionStatus::kFailed) {
        event.status = "failed";
        event.message =
            "a service or agent failed (see its log); not stored, a resume "
            "runs it again";
      } else {
        event.status = std::string(storage::MissionStatusName(record->status));
        event.mission_time_s = record->mission_time_s;
        event.wall_time_s = record->wall_time_s;
        absl::StatusOr<storage::SaveOutcome> saved = hooks.save(*record);
        if (!saved.ok()) {
          event.status = "error";
          event.message = absl::StrCat("cannot store: ",
                                       std::string(saved.status().message()));
        } else {
          event.ok = true;
          if (!saved->mission_id) {
            event.message = absl::StrCat("spooled to ", saved->spool_path);
          }
        }
        if (event.ok && !saved->mission_id) {
          event.status += " (spooled)";
          spooled = true;
        }
      }
      std::lock_guard lock(mu);
      --p.running;
      if (spooled) ++p.spooled;
      if (discard) {
        // Neither done nor failed: it goes back to the runs left to do.
      } else if (event.ok) {
        ++p.done;
        if (record->status != storage::MissionStatus::kCompleted) {
          ++p.not_completed;
        }
      } else {
        ++p.failed;
        outcome.failures.push_back(
            absl::StrCat(run->Label(), ": ", event.message));
      }
      notify(&event);
    }
    std::lock_guard lock(mu);
    --workers_left;
    cv.notify_all();
  };

  {
    std::lock_guard lock(mu);
    notify(nullptr);
  }
  std::vector<std::thread> threads;
  const int started = workers_left;
  for (int i = 0; i < started; ++i) threads.emplace_back(worker);
  {
    std::unique_lock lock(mu);
    while (workers_left > 0) {
      if (!cv.wait_for(lock, std::chrono::seconds(1),
                       [&] { return workers_left == 0; })) {
        notify(nullptr);
      }
    }
  }
  for (std::thread& t : threads) t.join();
  std::lock_guard lock(mu);
  outcome.interrupted = p.done + p.failed < p.to_run;
  notify(nullptr);
  return outcome;
}

std::string FormatDuration(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) return "?";
  const int64_t s = static_cast<int64_t>(std::llround(seconds));
  if (s >= 3600) return absl::StrFormat("%dh %02dm", s / 3600, s % 3600 / 60);
  if (s >= 60) return absl::StrFormat("%dm %02ds", s / 60, s % 60);
  return absl::StrFormat("%ds", s);
}

std::string FormatProgressBar(const SweepProgress& p, int width) {
  const int finished = p.done + p.failed;
  const double fraction =
      p.to_run > 0 ? static_cast<double>(finished) / p.to_run : 1.0;
  const int filled = static_cast<int>(std::floor(fraction * width));
  std::string bar = "[";
  bar.append(filled, '#');
  bar.append(width - filled, '.');
  bar += "]";
  std::string out = absl::StrFormat(
      "%s %*d/%d", bar, static_cast<int>(absl::StrCat(p.to_run).size()),
      finished, p.to_run);
  if (p.failed > 0) absl::StrAppend(&out, "  ", p.failed, " failed");
  if (p.not_completed > 0) {
    absl::StrAppend(&out, "  ", p.not_completed, " not completed");
  }
  if (p.spooled > 0) absl::StrAppend(&out, "  ", p.spooled, " spooled");
  absl::StrAppend(&out, "  ", p.running, " running  ",
                  FormatDuration(p.elapsed_s), " elapsed");
  absl::StrAppend(&out, "  ETA ",
                  p.eta_s ? FormatDuration(*p.eta_s) : std::string("?"));
  return out;
}

}  // namespace simcov::study
