#include "storage/spool.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "storage/mission_json.h"

namespace simcov::storage {
namespace {

namespace fs = std::filesystem;

absl::Status WriteDurably(const std::string& path, const std::string& text) {
  const int fd =
      open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    return absl::InternalError(
        absl::StrCat("cannot create ", path, ": ", std::strerror(errno)));
  }
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      close(fd);
      return absl::InternalError(
          absl::StrCat("cannot write ", path, ": ", std::strerror(err)));
    }
    written += static_cast<size_t>(n);
  }
  const bool synced = fsync(fd) == 0;
  const int err = errno;
  close(fd);
  if (!synced) {
    return absl::InternalError(
        absl::StrCat("cannot fsync ", path, ": ", std::strerror(err)));
  }
  return absl::OkStatus();
}

absl::Status Reject(const fs::path& file, const std::string& reason,
                    FlushReport& report) {
  const fs::path dir = file.parent_path() / "rejected";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!ec) fs::rename(file, dir / file.filename(), ec);
  if (ec) {
    return absl::InternalError(absl::StrCat("cannot move ", file.string(),
                                            " to ", dir.string(), ": ",
                                            ec.message()));
  }
  report.rejected.push_back(
      absl::StrCat(file.filename().string(), ": ", reason));
  return absl::OkStatus();
}

}  // namespace

absl::Status KeepRejectedMission(const MissionRecord& record,
                                 const std::string& spool_dir,
                                 const absl::Status& why) {
  const fs::path dir = fs::path(spool_dir) / "rejected";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string name = record.uid.empty() ? "mission" : record.uid;
  const fs::path path = dir / (name + ".json");
  absl::Status written =
      ec ? absl::InternalError(ec.message())
         : WriteDurably(path.string(),
                        ToJson(record, JsonDetail::kFull).dump());
  if (!written.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat(why.message(), "; the record could not be kept either (",
                     written.message(), ")"));
  }
  return absl::InvalidArgumentError(
      absl::StrCat(why.message(), "; the mission is kept in ", path.string()));
}

absl::StatusOr<std::string> SpoolMission(const MissionRecord& record,
                                         const std::string& spool_dir) {
  if (absl::Status s = Validate(record); !s.ok()) return s;
  std::error_code ec;
  fs::create_directories(spool_dir, ec);
  if (ec) {
    return absl::InternalError(
        absl::StrCat("cannot create ", spool_dir, ": ", ec.message()));
  }
  const fs::path final_path = fs::path(spool_dir) / (record.uid + ".json");
  const fs::path tmp_path = fs::path(spool_dir) / ("." + record.uid + ".tmp");
  if (absl::Status s = WriteDurably(tmp_path.string(),
                                    ToJson(record, JsonDetail::kFull).dump());
      !s.ok()) {
    return s;
  }
  fs::rename(tmp_path, final_path, ec);
  if (ec) {
    return absl::InternalError(
        absl::StrCat("cannot rename ", tmp_path.string(), ": ", ec.message()));
  }
  return final_path.string();
}

std::vector<std::string> SpooledFiles(const std::string& spool_dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(spool_dir, ec)) {
    const fs::path& p = entry.path();
    if (entry.is_regular_file() && p.extension() == ".json" &&
        p.filename().string()[0] != '.') {
      files.push_back(p.string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

absl::StatusOr<FlushReport> FlushSpool(Store& store,
                                       const std::string& spool_dir) {
  FlushReport report;
  for (const std::string& file : SpooledFiles(spool_dir)) {
    std::ifstream in(file);
    if (!in) continue;  // flushed meanwhile by another process
    std::stringstream text;
    text << in.rdbuf();
    in.close();
    nlohmann::json json =
        nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
    if (json.is_discarded()) {
      if (absl::Status s = Reject(file, "not JSON", report); !s.ok()) return s;
      continue;
    }
    absl::StatusOr<MissionRecord> record = FromJson(json);
    absl::Status valid = record.ok() ? Validate(*record) : record.status();
    if (!valid.ok()) {
      if (absl::Status s = Reject(file, std::string(valid.message()), report);
          !s.ok()) {
        return s;
      }
      continue;
    }
    record->id = 0;
    absl::StatusOr<SaveResult> saved = store.SaveMission(*record);
    if (!saved.ok()) {
      if (absl::IsInvalidArgument(saved.status())) {
        if (absl::Status s =
                Reject(file, std::string(saved.status().message()), report);
            !s.ok()) {
          return s;
        }
        continue;
      }
      return saved.status();
    }
    // Deleted only once stored: a flush cut short here stores nothing twice
    // next time, as the uid is already there.
    std::error_code ec;
    fs::remove(file, ec);
    ++(saved->inserted ? report.stored : report.already_stored);
  }
  return report;
}

}  // namespace simcov::storage
