#include "storage/pg_store.h"

#include <libpq-fe.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "storage/migrations.h"
#include "storage/mission_json.h"

namespace simcov::storage {
namespace {

// Key of the advisory lock that serialises migrations across processes
// ("simcov" in ASCII).
constexpr int64_t kMigrationLockKey = 0x73696d636f76;

// Owns one PGresult.
class Result {
 public:
  Result() = default;
  explicit Result(PGresult* res) : res_(res) {}
  Result(Result&& other) noexcept : res_(std::exchange(other.res_, nullptr)) {}
  Result& operator=(Result&& other) noexcept {
    std::swap(res_, other.res_);
    return *this;
  }
  ~Result() { PQclear(res_); }
  PGresult* get() const { return res_; }
  int rows() const { return PQntuples(res_); }

 private:
  PGresult* res_ = nullptr;
};

// Text-format statement parameters; std::nullopt is SQL NULL.
class Params {
 public:
  Params& Add(std::string value) {
    values_.emplace_back(std::move(value));
    return *this;
  }
  Params& Add(std::optional<std::string> value) {
    values_.push_back(std::move(value));
    return *this;
  }
  Params& Add(const char* value) { return Add(std::string(value)); }
  Params& Add(absl::string_view value) { return Add(std::string(value)); }
  Params& Add(int64_t value) { return Add(absl::StrCat(value)); }
  Params& Add(int value) { return Add(absl::StrCat(value)); }
  Params& AddNull() {
    values_.emplace_back(std::nullopt);
    return *this;
  }
  int size() const { return static_cast<int>(values_.size()); }
  std::vector<const char*> Pointers() const {
    std::vector<const char*> out;
    out.reserve(values_.size());
    for (const auto& v : values_) out.push_back(v ? v->c_str() : nullptr);
    return out;
  }

 private:
  std::vector<std::optional<std::string>> values_;
};

// Shortest text that parses back to exactly `v` (PostgreSQL's float8in and
// std::from_chars both round correctly).
std::string DoubleText(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, end);
}

std::optional<std::string> OptionalDoubleText(const std::optional<double>& v) {
  if (!v.has_value()) return std::nullopt;
  return DoubleText(*v);
}

// Array literals for unnest() parameters.
template <class T, class F>
std::string ArrayLiteral(const std::vector<T>& items, F&& element) {
  std::string out = "{";
  for (size_t i = 0; i < items.size(); ++i) {
    if (i) out.push_back(',');
    out += element(items[i]);
  }
  out.push_back('}');
  return out;
}

std::string QuotedElement(absl::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  out.push_back('"');
  return out;
}

std::string NullableDouble(const std::optional<double>& v) {
  return v.has_value() ? DoubleText(*v) : "NULL";
}

// Where `conninfo` points, without secrets.
std::string DescribeConninfo(const std::string& conninfo) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(conninfo.c_str(), &error);
  if (options == nullptr) {
    std::string message = error ? error : "unparsable connection string";
    PQfreemem(error);
    return absl::StrCat("<", absl::StripTrailingAsciiWhitespace(message), ">");
  }
  std::vector<std::string> parts;
  for (PQconninfoOption* o = options; o->keyword != nullptr; ++o) {
    if (o->val == nullptr || *o->val == '\0') continue;
    const absl::string_view key = o->keyword;
    if (key == "host" || key == "hostaddr" || key == "port" ||
        key == "dbname" || key == "user") {
      parts.push_back(absl::StrCat(key, "=", o->val));
    }
  }
  PQconninfoFree(options);
  return parts.empty() ? "<libpq defaults>" : absl::StrJoin(parts, " ");
}

std::string TrimmedError(const char* message) {
  return std::string(
      absl::StripTrailingAsciiWhitespace(message ? message : ""));
}

// Maps a failed command to a status. Connection trouble is UNAVAILABLE (so
// the caller may spool), rejected data INVALID_ARGUMENT, the rest INTERNAL.
absl::Status CommandError(PGconn* conn, const PGresult* res,
                          absl::string_view context) {
  const char* state = res ? PQresultErrorField(res, PG_DIAG_SQLSTATE) : nullptr;
  const std::string sqlstate = state ? state : "";
  std::string message = res ? TrimmedError(PQresultErrorMessage(res)) : "";
  if (message.empty()) message = TrimmedError(PQerrorMessage(conn));
  if (res != nullptr) {
    if (const char* detail = PQresultErrorField(res, PG_DIAG_MESSAGE_DETAIL)) {
      absl::StrAppend(&message, " (", detail, ")");
    }
  }
  std::string text = absl::StrCat(context, ": ", message);
  if (!sqlstate.empty()) absl::StrAppend(&text, " [SQLSTATE ", sqlstate, "]");
  if (PQstatus(conn) == CONNECTION_BAD || absl::StartsWith(sqlstate, "08") ||
      absl::StartsWith(sqlstate, "57P")) {
    return absl::UnavailableError(text);
  }
  if (absl::StartsWith(sqlstate, "23") || absl::StartsWith(sqlstate, "22")) {
    return absl::InvalidArgumentError(text);
  }
  return absl::InternalError(text);
}

absl::StatusOr<Result> Exec(PGconn* conn, const char* sql, const Params& params,
                            absl::string_view context) {
  const std::vector<const char*> values = params.Pointers();
  Result res(PQexecParams(conn, sql, params.size(), nullptr, values.data(),
                          nullptr, nullptr, /*resultFormat=*/0));
  const ExecStatusType status = PQresultStatus(res.get());
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    return CommandError(conn, res.get(), context);
  }
  return res;
}

absl::Status ExecOk(PGconn* conn, const char* sql, const Params& params,
                    absl::string_view context) {
  return Exec(conn, sql, params, context).status();
}

// Prepared statements one session keeps (ListMissions' shapes: filter
// combinations, cursors, limits and offsets).
constexpr size_t kMaxPreparedStatements = 64;

// Runs `sql` as a named prepared statement of this session, preparing it on
// first use (`prepared` maps SQL text to statement name; `created` counts
// the names handed out). Saves the parse and plan of every later call.
absl::StatusOr<Result> ExecPrepared(
    PGconn* conn, std::map<std::string, std::string>& prepared,
    int64_t& created, const std::string& sql, const Params& params,
    absl::string_view context) {
  auto it = prepared.find(sql);
  if (it == prepared.end()) {
    if (prepared.size() >= kMaxPreparedStatements) {
      // Bounded: start over rather than keep every statement ever seen.
      if (absl::Status s =
              ExecOk(conn, "DEALLOCATE ALL", Params(), "DEALLOCATE");
          !s.ok()) {
        return s;
      }
      prepared.clear();
    }
    std::string name = absl::StrCat("simcov_", ++created);
    Result made(
        PQprepare(conn, name.c_str(), sql.c_str(), params.size(), nullptr));
    if (PQresultStatus(made.get()) != PGRES_COMMAND_OK) {
      return CommandError(conn, made.get(),
                          absl::StrCat(context, " (preparing)"));
    }
    it = prepared.emplace(sql, std::move(name)).first;
  }
  const std::vector<const char*> values = params.Pointers();
  Result res(PQexecPrepared(conn, it->second.c_str(), params.size(),
                            values.data(), nullptr, nullptr,
                            /*resultFormat=*/0));
  const ExecStatusType status = PQresultStatus(res.get());
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    return CommandError(conn, res.get(), context);
  }
  return res;
}

// Reads one result row, checking every value; the first bad value becomes a
// DATA_LOSS status naming table, column, mission and value.
class RowReader {
 public:
  RowReader(const Result& res, int row, absl::string_view table,
            int64_t mission_id, absl::Status* status)
      : res_(res.get()),
        row_(row),
        table_(table),
        mission_id_(mission_id),
        status_(status) {}

  bool IsNull(int col) const { return PQgetisnull(res_, row_, col); }
  absl::string_view Raw(int col) const {
    return absl::string_view(PQgetvalue(res_, row_, col),
                             PQgetlength(res_, row_, col));
  }

  std::string Text(int col) {
    if (IsNull(col)) return Bad(col, "NULL", "expected text"), "";
    return std::string(Raw(col));
  }
  std::optional<std::string> OptionalText(int col) {
    if (IsNull(col)) return std::nullopt;
    return std::string(Raw(col));
  }

  template <class T>
  T Integer(int col) {
    T value{};
    if (!ParseInteger(col, &value)) return T{};
    return value;
  }
  template <class T>
  std::optional<T> OptionalInteger(int col) {
    if (IsNull(col)) return std::nullopt;
    return Integer<T>(col);
  }

  double Double(int col) {
    if (IsNull(col)) return Bad(col, "NULL", "expected a finite number"), 0;
    return ParseDouble(col, Raw(col));
  }
  std::optional<double> OptionalDouble(int col) {
    if (IsNull(col)) return std::nullopt;
    return ParseDouble(col, Raw(col));
  }

  bool Bool(int col) {
    const absl::string_view v = IsNull(col) ? "NULL" : Raw(col);
    if (v == "t") return true;
    if (v == "f") return false;
    Bad(col, v, "expected a boolean");
    return false;
  }

  // "{1,2,3}" of integers or numbers.
  std::vector<absl::string_view> ArrayElements(int col) {
    const absl::string_view v = IsNull(col) ? "NULL" : Raw(col);
    if (v.size() < 2 || v.front() != '{' || v.back() != '}') {
      Bad(col, v, "expected a one-dimensional array");
      return {};
    }
    const absl::string_view inner = v.substr(1, v.size() - 2);
    if (inner.empty()) return {};
    return absl::StrSplit(inner, ',');
  }
  std::vector<int> IntArray(int col) {
    std::vector<int> out;
    for (absl::string_view e : ArrayElements(col)) {
      int value = 0;
      auto [ptr, ec] = std::from_chars(e.data(), e.data() + e.size(), value);
      if (ec != std::errc() || ptr != e.data() + e.size()) {
        Bad(col, Raw(col), "expected an array of integers");
        return {};
      }
      out.push_back(value);
    }
    return out;
  }
  std::vector<double> DoubleArray(int col) {
    std::vector<double> out;
    for (absl::string_view e : ArrayElements(col)) {
      out.push_back(ParseDouble(col, e));
    }
    return out;
  }

  template <class Enum, class Parse>
  Enum EnumValue(int col, Parse&& parse) {
    const absl::string_view v = IsNull(col) ? "NULL" : Raw(col);
    auto parsed = parse(v);
    if (!parsed.ok()) {
      Bad(col, v, parsed.status().message());
      return Enum{};
    }
    return *parsed;
  }

  void Bad(int col, absl::string_view value, absl::string_view why) {
    if (!status_->ok()) return;
    std::string shown(value.substr(0, 60));
    if (value.size() > 60) shown += "...";
    *status_ = absl::DataLossError(absl::StrCat(
        table_, ".", PQfname(res_, col),
        mission_id_ ? absl::StrCat(" of mission ", mission_id_) : "",
        " holds '", shown, "': ", why));
  }

 private:
  template <class T>
  bool ParseInteger(int col, T* value) {
    const absl::string_view v = IsNull(col) ? "NULL" : Raw(col);
    auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), *value);
    if (ec != std::errc() || ptr != v.data() + v.size()) {
      Bad(col, v, "expected an integer in range");
      return false;
    }
    return true;
  }

  double ParseDouble(int col, absl::string_view v) {
    double value = 0;
    auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), value);
    const bool parsed = ec == std::errc() && ptr == v.data() + v.size();
    if (!parsed || !std::isfinite(value)) {
      Bad(col, v, "expected a finite number");
      return 0;
    }
    return value;
  }

  const PGresult* res_;
  int row_;
  absl::string_view table_;
  int64_t mission_id_;
  absl::Status* status_;
};

uint64_t Fnv1a64(absl::string_view text) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string Checksum(absl::string_view sql) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx",
                static_cast<unsigned long long>(Fnv1a64(sql)));
  return buf;
}

constexpr std::array<absl::string_view, 4> kVariantOrder = {"AD", "OB", "SB",
                                                            "FP"};

Timestamp FromMicros(int64_t us) {
  return Timestamp(std::chrono::microseconds(us));
}

// Columns of a mission summary row, shared by GetMission and ListMissions.
constexpr const char* kSummaryColumns =
    "m.id, m.uid, m.scenario, m.variant, m.k, m.drones, m.seed, m.status, "
    "m.completed, m.mission_time_s, m.coverage_fraction, "
    "m.mean_delta_px_per_m, s.name, m.run_index, "
    "(extract(epoch FROM m.started_at) * 1000000)::bigint, m.wall_time_s, "
    "m.collisions, m.separation_violations, m.planned_delta_px_per_m, "
    "m.agents_done_at_s, m.collision_s, m.object_distance_violations";

// Reads the kSummaryColumns starting at column `first`.
MissionSummary ReadSummary(RowReader& r, int first = 0) {
  const int c = first;
  MissionSummary s;
  s.id = r.Integer<int64_t>(c + 0);
  s.uid = r.Text(c + 1);
  s.scenario = r.Text(c + 2);
  s.variant = r.EnumValue<Variant>(c + 3, ParseVariant);
  s.k = r.Integer<int>(c + 4);
  s.drones = r.Integer<int>(c + 5);
  s.seed = r.Integer<uint64_t>(c + 6);
  s.status = r.EnumValue<MissionStatus>(c + 7, ParseMissionStatus);
  s.completed = r.Bool(c + 8);
  s.mission_time_s = r.Double(c + 9);
  s.coverage_fraction = r.Double(c + 10);
  s.mean_delta_px_per_m = r.OptionalDouble(c + 11);
  s.study = r.OptionalText(c + 12);
  s.run_index = r.OptionalInteger<int>(c + 13);
  s.started_at = FromMicros(r.Integer<int64_t>(c + 14));
  s.wall_time_s = r.Double(c + 15);
  s.collisions = r.Integer<int64_t>(c + 16);
  s.separation_violations = r.Integer<int64_t>(c + 17);
  s.planned_delta_px_per_m = r.OptionalDouble(c + 18);
  s.agents_done_at_s = r.OptionalDouble(c + 19);
  s.collision_s = r.Double(c + 20);
  s.object_distance_violations = r.Integer<int64_t>(c + 21);
  return s;
}

Stat ReadStat(RowReader& r, int n_col, int mean_col, int std_col) {
  Stat s;
  s.n = r.Integer<int64_t>(n_col);
  if (s.n > 0) s.mean = r.Double(mean_col);
  if (s.n > 1) s.stddev = r.Double(std_col);
  return s;
}

}  // namespace

absl::Status PgStoreOptions::Validate() const {
  if (connect_timeout_s < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "connect_timeout_s must be >= 1, got ", connect_timeout_s));
  }
  char* error = nullptr;
  PQconninfoOption* parsed = PQconninfoParse(conninfo.c_str(), &error);
  if (parsed == nullptr) {
    std::string message = TrimmedError(error);
    PQfreemem(error);
    return absl::InvalidArgumentError(
        absl::StrCat("conninfo is not a libpq connection string: ", message));
  }
  PQconninfoFree(parsed);
  return absl::OkStatus();
}

absl::Status MissionFilter::Validate() const {
  if (limit < 1 || limit > 10000) {
    return absl::InvalidArgumentError(
        absl::StrCat("limit must be in 1..10000, got ", limit));
  }
  if (offset < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("offset must be >= 0, got ", offset));
  }
  if (k.has_value() && *k < 1) {
    return absl::InvalidArgumentError(absl::StrCat("k must be >= 1, got ", *k));
  }
  if (drones.has_value() && *drones < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("drones must be >= 1, got ", *drones));
  }
  if (before_id.has_value() && *before_id < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("before_id must be >= 1, got ", *before_id));
  }
  if (after_id.has_value() && *after_id < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("after_id must be >= 0, got ", *after_id));
  }
  if (before_id.has_value() && after_id.has_value()) {
    return absl::InvalidArgumentError(
        "before_id and after_id cannot both be set");
  }
  if ((before_id.has_value() || after_id.has_value()) && offset != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("offset must be 0 with ",
                     before_id ? "before_id" : "after_id", ", got ", offset));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<PgStore>> PgStore::Connect(
    PgStoreOptions options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  const std::string timeout = absl::StrCat(options.connect_timeout_s);
  // Our defaults first; the expanded conninfo (dbname) overrides them.
  const char* keywords[] = {"connect_timeout", "fallback_application_name",
                            "dbname", nullptr};
  const char* values[] = {timeout.c_str(), "simcov", options.conninfo.c_str(),
                          nullptr};
  PGconn* conn = PQconnectdbParams(keywords, values, /*expand_dbname=*/1);
  if (conn == nullptr) {
    return absl::ResourceExhaustedError(
        "libpq could not allocate a connection");
  }
  if (PQstatus(conn) != CONNECTION_OK) {
    absl::Status status = absl::UnavailableError(absl::StrCat(
        "cannot connect to PostgreSQL at ", DescribeConninfo(options.conninfo),
        ": ", TrimmedError(PQerrorMessage(conn))));
    PQfinish(conn);
    return status;
  }
  if (PQserverVersion(conn) < 130000) {
    absl::Status status = absl::FailedPreconditionError(
        absl::StrCat("PostgreSQL >= 13 is required, server at ",
                     DescribeConninfo(options.conninfo), " is version ",
                     PQserverVersion(conn)));
    PQfinish(conn);
    return status;
  }
  std::unique_ptr<PgStore> store(new PgStore(std::move(options), conn));
  if (absl::Status s = store->ConfigureSession(); !s.ok()) return s;
  return store;
}

PgStore::PgStore(PgStoreOptions options, pg_conn* conn)
    : options_(std::move(options)), conn_(conn) {
  // Notices (e.g. "relation already exists, skipping") are not errors.
  PQsetNoticeProcessor(
      conn_, [](void*, const char*) {}, nullptr);
}

PgStore::~PgStore() { PQfinish(conn_); }

std::string PgStore::Describe() const {
  return DescribeConninfo(options_.conninfo);
}

absl::Status PgStore::ConfigureSession() {
  // Shortest exact float output (PostgreSQL >= 12) so doubles round-trip.
  return ExecOk(conn_,
                "SELECT set_config('extra_float_digits', '3', false), "
                "set_config('client_min_messages', 'warning', false)",
                Params(), "configuring the session");
}

absl::Status PgStore::EnsureConnected() {
  if (PQstatus(conn_) == CONNECTION_OK) return absl::OkStatus();
  PQreset(conn_);
  prepared_.clear();  // they belonged to the old session
  if (PQstatus(conn_) != CONNECTION_OK) {
    return absl::UnavailableError(
        absl::StrCat("lost the connection to PostgreSQL at ", Describe(), ": ",
                     TrimmedError(PQerrorMessage(conn_))));
  }
  return ConfigureSession();
}

absl::StatusOr<int> PgStore::SchemaVersion() {
  std::lock_guard lock(mutex_);
  if (absl::Status s = EnsureConnected(); !s.ok()) return s;
  absl::StatusOr<Result> exists =
      Exec(conn_, "SELECT to_regclass('schema_migrations') IS NOT NULL",
           Params(), "reading the schema version");
  if (!exists.ok()) return exists.status();
  if (absl::string_view(PQgetvalue(exists->get(), 0, 0)) != "t") return 0;
  absl::StatusOr<Result> res =
      Exec(conn_, "SELECT coalesce(max(version), 0) FROM schema_migrations",
           Params(), "reading the schema version");
  if (!res.ok()) return res.status();
  absl::Status status;
  RowReader row(*res, 0, "schema_migrations", 0, &status);
  const int version = row.Integer<int>(0);
  if (!status.ok()) return status;
  return version;
}

absl::Status PgStore::Migrate() {
  return MigrateTo(static_cast<int>(EmbeddedMigrations().size()));
}

absl::Status PgStore::MigrateTo(int target) {
  const std::vector<Migration>& migrations = EmbeddedMigrations();
  if (target < 1 || target > static_cast<int>(migrations.size())) {
    return absl::InvalidArgumentError(absl::StrCat(
        "schema version must be in 1..", migrations.size(), ", got ", target));
  }
  std::lock_guard lock(mutex_);
  if (absl::Status s = EnsureConnected(); !s.ok()) return s;
  for (size_t i = 0; i < migrations.size(); ++i) {
    if (migrations[i].version != static_cast<int>(i) + 1) {
      return absl::InternalError(absl::StrCat(
          "embedded migration ", migrations[i].name, " has version ",
          migrations[i].version, ", expected ", i + 1));
    }
  }
  const std::string key = absl::StrCat(kMigrationLockKey);
  // Session-level lock: a second process migrating at the same time waits
  // here and then finds everything applied.
  if (absl::Status s = ExecOk(conn_, "SELECT pg_advisory_lock($1::bigint)",
                              Params().Add(key), "taking the migration lock");
      !s.ok()) {
    return s;
  }
  auto apply = [&]() -> absl::Status {
    if (absl::Status s =
            ExecOk(conn_,
                   "CREATE TABLE IF NOT EXISTS schema_migrations ("
                   " version integer PRIMARY KEY,"
                   " name text NOT NULL,"
                   " checksum text NOT NULL,"
                   " applied_at timestamptz NOT NULL DEFAULT now())",
                   Params(), "creating schema_migrations");
        !s.ok()) {
      return s;
    }
    absl::StatusOr<Result> applied =
        Exec(conn_,
             "SELECT version, name, checksum FROM schema_migrations "
             "ORDER BY version",
             Params(), "reading schema_migrations");
    if (!applied.ok()) return applied.status();
    absl::Status status;
    std::vector<bool> done(migrations.size(), false);
    for (int row = 0; row < applied->rows(); ++row) {
      RowReader r(*applied, row, "schema_migrations", 0, &status);
      const int version = r.Integer<int>(0);
      const std::string name = r.Text(1);
      const std::string checksum = r.Text(2);
      if (!status.ok()) return status;
      if (version < 1 || version > static_cast<int>(migrations.size())) {
        return absl::FailedPreconditionError(absl::StrCat(
            "the database has schema version ", version, " (", name,
            "), newer than this simcov, which knows versions up to ",
            migrations.size()));
      }
      const Migration& m = migrations[version - 1];
      if (checksum != Checksum(m.sql)) {
        return absl::FailedPreconditionError(absl::StrCat(
            "migration ", m.name, " differs from the one applied to the ",
            "database as ", name, " (checksum ", checksum, " there, ",
            Checksum(m.sql), " here)"));
      }
      done[version - 1] = true;
    }
    for (const Migration& m : migrations) {
      if (done[m.version - 1] || m.version > target) continue;
      if (absl::Status s = ExecOk(conn_, "BEGIN", Params(), "BEGIN"); !s.ok()) {
        return s;
      }
      // The migration text is compiled into the binary, never user input;
      // PQexec because one file holds several statements.
      const std::string sql(m.sql);
      Result res(PQexec(conn_, sql.c_str()));
      absl::Status s;
      if (PQresultStatus(res.get()) != PGRES_COMMAND_OK &&
          PQresultStatus(res.get()) != PGRES_TUPLES_OK) {
        s = CommandError(conn_, res.get(),
                         absl::StrCat("applying migration ", m.name));
      }
      if (s.ok()) {
        s = ExecOk(conn_,
                   "INSERT INTO schema_migrations (version, name, checksum) "
                   "VALUES ($1::integer, $2, $3)",
                   Params().Add(m.version).Add(m.name).Add(Checksum(m.sql)),
                   "recording migration");
      }
      if (s.ok()) s = ExecOk(conn_, "COMMIT", Params(), "COMMIT");
      if (!s.ok()) {
        Result rollback(PQexec(conn_, "ROLLBACK"));
        return s;
      }
    }
    return absl::OkStatus();
  };
  absl::Status status = apply();
  absl::Status unlock =
      ExecOk(conn_, "SELECT pg_advisory_unlock($1::bigint)", Params().Add(key),
             "releasing the migration lock");
  return status.ok() ? unlock : status;
}

absl::Status PgStore::Step(absl::string_view step) {
  if (!options_.after_write_step) return absl::OkStatus();
  return options_.after_write_step(step);
}

absl::StatusOr<SaveResult> PgStore::SaveMission(const MissionRecord& record) {
  if (absl::Status s = storage::Validate(record); !s.ok()) return s;
  std::lock_guard lock(mutex_);
  if (absl::Status s = EnsureConnected(); !s.ok()) return s;
  if (absl::Status s = ExecOk(conn_, "BEGIN", Params(), "BEGIN"); !s.ok()) {
    return s;
  }
  absl::StatusOr<SaveResult> result = SaveInTransaction(record);
  if (result.ok()) {
    if (absl::Status s = ExecOk(conn_, "COMMIT", Params(), "COMMIT"); !s.ok()) {
      return s;
    }
    return result;
  }
  if (PQstatus(conn_) == CONNECTION_OK) {
    Result rollback(PQexec(conn_, "ROLLBACK"));
  }
  return result.status();
}

absl::StatusOr<SaveResult> PgStore::SaveInTransaction(const MissionRecord& r) {
  std::optional<std::string> study_id;
  if (r.study.has_value()) {
    if (absl::Status s = ExecOk(conn_,
                                "INSERT INTO studies (name) VALUES ($1) "
                                "ON CONFLICT (name) DO NOTHING",
                                Params().Add(*r.study), "storing the study");
        !s.ok()) {
      return s;
    }
    absl::StatusOr<Result> res =
        Exec(conn_, "SELECT id FROM studies WHERE name = $1",
             Params().Add(*r.study), "reading the study id");
    if (!res.ok()) return res.status();
    study_id = std::string(PQgetvalue(res->get(), 0, 0));
  }

  Params p;
  p.Add(r.uid)
      .Add(study_id)
      .Add(r.run_index ? std::optional(absl::StrCat(*r.run_index))
                       : std::nullopt)
      .Add(r.scenario)
      .Add(r.scenario_hash)
      .Add(r.software_version)
      .Add(r.config_json)
      .Add(VariantName(r.variant))
      .Add(r.k)
      .Add(r.drones)
      .Add(absl::StrCat(r.seed))
      .Add(MissionStatusName(r.status))
      .Add(FormatTimestamp(r.started_at))
      .Add(FormatTimestamp(r.ended_at))
      .Add(r.completed ? "true" : "false")
      .Add(DoubleText(r.mission_time_s))
      .Add(DoubleText(r.coverage_fraction))
      .Add(OptionalDoubleText(r.mean_delta_px_per_m))
      .Add(r.messages.sent)
      .Add(r.messages.delivered)
      .Add(r.messages.dropped)
      .Add(r.collisions)
      .Add(r.separation_violations)
      .Add(DoubleText(r.wall_time_s))
      .Add(DoubleText(r.sim_speed_factor))
      .Add(OptionalDoubleText(r.planned_delta_px_per_m))
      .Add(OptionalDoubleText(r.agents_done_at_s))
      .Add(DoubleText(r.collision_s))
      .Add(r.object_distance_violations);
  absl::StatusOr<Result> inserted = Exec(
      conn_,
      "INSERT INTO missions (uid, study_id, run_index, scenario, "
      "scenario_hash, software_version, config, variant, k, drones, seed, "
      "status, started_at, ended_at, completed, mission_time_s, "
      "coverage_fraction, mean_delta_px_per_m, messages_sent, "
      "messages_delivered, messages_dropped, collisions, "
      "separation_violations, wall_time_s, sim_speed_factor, "
      "planned_delta_px_per_m, agents_done_at_s, collision_s, "
      "object_distance_violations) VALUES "
      "($1::uuid, $2::bigint, $3::integer, $4, $5, $6, $7::json, $8, "
      "$9::integer, $10::integer, $11::numeric, $12, $13::timestamptz, "
      "$14::timestamptz, $15::boolean, $16::float8, $17::float8, $18::float8, "
      "$19::bigint, $20::bigint, $21::bigint, $22::bigint, $23::bigint, "
      "$24::float8, $25::float8, $26::float8, $27::float8, $28::float8, "
      "$29::bigint) "
      "ON CONFLICT (uid) DO NOTHING RETURNING id",
      p, "storing the mission");
  if (!inserted.ok()) return inserted.status();
  if (inserted->rows() == 0) {
    // Stored before (a spool flushed twice, a retried save): keep the first.
    absl::StatusOr<Result> existing =
        Exec(conn_, "SELECT id FROM missions WHERE uid = $1::uuid",
             Params().Add(r.uid), "reading the stored mission id");
    if (!existing.ok()) return existing.status();
    absl::Status status;
    RowReader row(*existing, 0, "missions", 0, &status);
    const int64_t id = row.Integer<int64_t>(0);
    if (!status.ok()) return status;
    return SaveResult{.id = id, .inserted = false};
  }
  absl::Status status;
  RowReader id_row(*inserted, 0, "missions", 0, &status);
  const int64_t id = id_row.Integer<int64_t>(0);
  if (!status.ok()) return status;
  const std::string mission_id = absl::StrCat(id);
  if (absl::Status s = Step("mission"); !s.ok()) return s;

  if (!r.objects.empty()) {
    Params op;
    op.Add(mission_id)
        .Add(ArrayLiteral(
            r.objects,
            [](const ObjectTimes& o) { return QuotedElement(o.id); }))
        .Add(ArrayLiteral(r.objects,
                          [](const ObjectTimes& o) {
                            return NullableDouble(o.detected_at_s);
                          }))
        .Add(ArrayLiteral(
            r.objects,
            [](const ObjectTimes& o) { return NullableDouble(o.ready_at_s); }))
        .Add(ArrayLiteral(r.objects, [](const ObjectTimes& o) {
          return NullableDouble(o.covered_at_s);
        }));
    if (absl::Status s = ExecOk(
            conn_,
            "INSERT INTO mission_objects (mission_id, ord, object_id, "
            "detected_at_s, ready_at_s, covered_at_s) "
            "SELECT $1::bigint, u.ord - 1, u.object_id, u.d, u.r, u.c FROM "
            "unnest($2::text[], $3::float8[], $4::float8[], $5::float8[]) "
            "WITH ORDINALITY AS u(object_id, d, r, c, ord)",
            op, "storing the objects");
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = Step("objects"); !s.ok()) return s;

  if (!r.drone_stats.empty()) {
    auto column = [&](double DroneStats::*field) {
      return ArrayLiteral(r.drone_stats, [field](const DroneStats& d) {
        return DoubleText(d.*field);
      });
    };
    Params dp;
    dp.Add(mission_id)
        .Add(ArrayLiteral(
            r.drone_stats,
            [](const DroneStats& d) { return absl::StrCat(d.id); }))
        .Add(column(&DroneStats::explore_s))
        .Add(column(&DroneStats::observe_s))
        .Add(column(&DroneStats::auction_s))
        .Add(column(&DroneStats::cover_s))
        .Add(column(&DroneStats::distance_m));
    if (absl::Status s = ExecOk(
            conn_,
            "INSERT INTO mission_drones (mission_id, ord, drone_id, explore_s, "
            "observe_s, auction_s, cover_s, distance_m) "
            "SELECT $1::bigint, u.ord - 1, u.drone_id, u.e, u.o, u.a, u.c, "
            "u.d FROM unnest($2::integer[], $3::float8[], $4::float8[], "
            "$5::float8[], $6::float8[], $7::float8[]) "
            "WITH ORDINALITY AS u(drone_id, e, o, a, c, d, ord)",
            dp, "storing the drones");
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = Step("drones"); !s.ok()) return s;

  if (!r.messages_by_type.empty()) {
    std::vector<std::string> types, sent, delivered, dropped;
    for (const auto& [type, c] : r.messages_by_type) {
      types.push_back(QuotedElement(type));
      sent.push_back(absl::StrCat(c.sent));
      delivered.push_back(absl::StrCat(c.delivered));
      dropped.push_back(absl::StrCat(c.dropped));
    }
    auto plain = [](const std::string& s) { return s; };
    Params mp;
    mp.Add(mission_id)
        .Add(ArrayLiteral(types, plain))
        .Add(ArrayLiteral(sent, plain))
        .Add(ArrayLiteral(delivered, plain))
        .Add(ArrayLiteral(dropped, plain));
    if (absl::Status s = ExecOk(
            conn_,
            "INSERT INTO mission_messages (mission_id, message_type, sent, "
            "delivered, dropped) SELECT $1::bigint, u.* FROM "
            "unnest($2::text[], $3::bigint[], $4::bigint[], $5::bigint[]) AS u",
            mp, "storing the message counters");
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = Step("messages"); !s.ok()) return s;

  if (!r.role_intervals.empty()) {
    Params rp;
    rp.Add(mission_id)
        .Add(ArrayLiteral(
            r.role_intervals,
            [](const RoleInterval& i) { return absl::StrCat(i.drone_id); }))
        .Add(ArrayLiteral(r.role_intervals,
                          [](const RoleInterval& i) {
                            return std::string(RoleName(i.role));
                          }))
        .Add(ArrayLiteral(
            r.role_intervals,
            [](const RoleInterval& i) { return DoubleText(i.start_s); }))
        .Add(ArrayLiteral(r.role_intervals, [](const RoleInterval& i) {
          return DoubleText(i.end_s);
        }));
    if (absl::Status s = ExecOk(
            conn_,
            "INSERT INTO role_intervals (mission_id, ord, drone_id, role, "
            "start_s, end_s) SELECT $1::bigint, u.ord - 1, u.drone_id, u.role, "
            "u.start_s, u.end_s FROM unnest($2::integer[], $3::text[], "
            "$4::float8[], $5::float8[]) "
            "WITH ORDINALITY AS u(drone_id, role, start_s, end_s, ord)",
            rp, "storing the role intervals");
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = Step("role_intervals"); !s.ok()) return s;

  if (!r.captures.empty()) {
    Params cp;
    cp.Add(mission_id)
        .Add(ArrayLiteral(
            r.captures,
            [](const Capture& c) { return absl::StrCat(c.group_id); }))
        // Each capture's own array travels as one quoted text element and is
        // cast per row: the teams are not all the same size.
        .Add(ArrayLiteral(r.captures,
                          [](const Capture& c) {
                            return QuotedElement(ArrayLiteral(
                                c.drone_ids,
                                [](int id) { return absl::StrCat(id); }));
                          }))
        .Add(ArrayLiteral(
            r.captures,
            [](const Capture& c) { return QuotedElement(c.object_id); }))
        .Add(ArrayLiteral(r.captures,
                          [](const Capture& c) {
                            std::vector<double> flat;
                            for (const auto& p : c.partition_corners_m) {
                              flat.insert(flat.end(), p.begin(), p.end());
                            }
                            return QuotedElement(
                                ArrayLiteral(flat, DoubleText));
                          }))
        .Add(ArrayLiteral(
            r.captures, [](const Capture& c) { return absl::StrCat(c.tick); }))
        .Add(ArrayLiteral(
            r.captures,
            [](const Capture& c) { return std::string(c.valid ? "t" : "f"); }))
        .Add(ArrayLiteral(r.captures, [](const Capture& c) {
          return QuotedElement(c.reason);
        }));
    if (absl::Status s = ExecOk(
            conn_,
            "INSERT INTO captures (mission_id, ord, group_id, drone_ids, "
            "object_id, partition_corners_m, tick, valid, reason) "
            "SELECT $1::bigint, u.ord - 1, u.g, u.d::integer[], u.o, "
            "u.p::float8[], u.t, u.v, u.r FROM unnest($2::bigint[], "
            "$3::text[], $4::text[], $5::text[], $6::bigint[], "
            "$7::boolean[], $8::text[]) "
            "WITH ORDINALITY AS u(g, d, o, p, t, v, r, ord)",
            cp, "storing the captures");
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = Step("captures"); !s.ok()) return s;

  if (!r.trajectories.empty()) {
    Result copy(PQexec(conn_,
                       "COPY trajectories (mission_id, ord, drone_id, t_s, "
                       "x_m, y_m, z_m, yaw_rad) FROM STDIN"));
    if (PQresultStatus(copy.get()) != PGRES_COPY_IN) {
      return CommandError(conn_, copy.get(), "starting the trajectory COPY");
    }
    std::string buffer;
    buffer.reserve(1 << 18);
    bool sent_ok = true;
    for (size_t i = 0; i < r.trajectories.size() && sent_ok; ++i) {
      const TrajectorySample& t = r.trajectories[i];
      absl::StrAppend(&buffer, mission_id, "\t", i, "\t", t.drone_id, "\t",
                      DoubleText(t.t_s), "\t", DoubleText(t.x_m), "\t",
                      DoubleText(t.y_m), "\t", DoubleText(t.z_m), "\t",
                      DoubleText(t.yaw_rad), "\n");
      if (buffer.size() >= (1 << 18) || i + 1 == r.trajectories.size()) {
        sent_ok = PQputCopyData(conn_, buffer.data(),
                                static_cast<int>(buffer.size())) == 1;
        buffer.clear();
      }
    }
    const bool ended =
        PQputCopyEnd(conn_, sent_ok ? nullptr : "client send failed") == 1;
    absl::Status copy_status;
    while (PGresult* raw = PQgetResult(conn_)) {
      Result res(raw);
      if (PQresultStatus(raw) != PGRES_COMMAND_OK && copy_status.ok()) {
        copy_status =
            CommandError(conn_, raw, "storing the trajectories (COPY)");
      }
    }
    if (copy_status.ok() && (!sent_ok || !ended)) {
      copy_status = CommandError(conn_, nullptr, "sending the trajectories");
    }
    if (!copy_status.ok()) return copy_status;
  }
  if (absl::Status s = Step("trajectories"); !s.ok()) return s;
  return SaveResult{.id = id, .inserted = true};
}

absl::StatusOr<MissionRecord> PgStore::GetMission(int64_t id) {
  std::lock_guard lock(mutex_);
  if (absl::Status s = EnsureConnected(); !s.ok()) return s;
  // One snapshot for the mission and all of its timelines.
  if (absl::Status s =
          ExecOk(conn_, "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY",
                 Params(), "BEGIN");
      !s.ok()) {
    return s;
  }
  absl::StatusOr<MissionRecord> record = ReadMission(id);
  Result end(PQexec(conn_, "COMMIT"));
  return record;
}

absl::StatusOr<MissionRecord> PgStore::ReadMission(int64_t id) {
  const std::string key = absl::StrCat(id);
  absl::StatusOr<Result> res =
      Exec(conn_,
           "SELECT m.uid, m.scenario, m.scenario_hash, m.software_version, "
           "m.config, s.name, m.run_index, "
           "(extract(epoch FROM m.started_at) * 1000000)::bigint, "
           "(extract(epoch FROM m.ended_at) * 1000000)::bigint, m.status, "
           "m.variant, m.k, m.drones, m.seed, m.completed, m.mission_time_s, "
           "m.coverage_fraction, m.mean_delta_px_per_m, m.messages_sent, "
           "m.messages_delivered, m.messages_dropped, m.collisions, "
           "m.separation_violations, m.wall_time_s, m.sim_speed_factor, "
           "m.planned_delta_px_per_m, m.agents_done_at_s, m.collision_s, "
           "m.object_distance_violations "
           "FROM missions m LEFT JOIN studies s ON s.id = m.study_id "
           "WHERE m.id = $1::bigint",
           Params().Add(key), "reading the mission");
  if (!res.ok()) return res.status();
  if (res->rows() == 0) {
    return absl::NotFoundError(absl::StrCat("no mission with id ", id));
  }
  absl::Status status;
  MissionRecord m;
  m.id = id;
  {
    RowReader r(*res, 0, "missions", id, &status);
    m.uid = r.Text(0);
    m.scenario = r.Text(1);
    m.scenario_hash = r.Text(2);
    m.software_version = r.Text(3);
    m.config_json = r.Text(4);
    m.study = r.OptionalText(5);
    m.run_index = r.OptionalInteger<int>(6);
    m.started_at = FromMicros(r.Integer<int64_t>(7));
    m.ended_at = FromMicros(r.Integer<int64_t>(8));
    m.status = r.EnumValue<MissionStatus>(9, ParseMissionStatus);
    m.variant = r.EnumValue<Variant>(10, ParseVariant);
    m.k = r.Integer<int>(11);
    m.drones = r.Integer<int>(12);
    m.seed = r.Integer<uint64_t>(13);
    m.completed = r.Bool(14);
    m.mission_time_s = r.Double(15);
    m.coverage_fraction = r.Double(16);
    m.mean_delta_px_per_m = r.OptionalDouble(17);
    m.messages.sent = r.Integer<int64_t>(18);
    m.messages.delivered = r.Integer<int64_t>(19);
    m.messages.dropped = r.Integer<int64_t>(20);
    m.collisions = r.Integer<int64_t>(21);
    m.separation_violations = r.Integer<int64_t>(22);
    m.wall_time_s = r.Double(23);
    m.sim_speed_factor = r.Double(24);
    m.planned_delta_px_per_m = r.OptionalDouble(25);
    m.agents_done_at_s = r.OptionalDouble(26);
    m.collision_s = r.Double(27);
    m.object_distance_violations = r.Integer<int64_t>(28);
  }
  if (!status.ok()) return status;

  // Reads the rows of one child table in the record's order.
  auto read_rows = [&](const char* sql, absl::string_view table,
                       auto&& read_row) -> absl::Status {
    absl::StatusOr<Result> rows =
        Exec(conn_, sql, Params().Add(key), absl::StrCat("reading ", table));
    if (!rows.ok()) return rows.status();
    for (int i = 0; i < rows->rows() && status.ok(); ++i) {
      RowReader r(*rows, i, table, id, &status);
      read_row(r);
    }
    return status;
  };

  if (absl::Status s = read_rows(
          "SELECT object_id, detected_at_s, ready_at_s, covered_at_s FROM "
          "mission_objects WHERE mission_id = $1::bigint ORDER BY ord",
          "mission_objects",
          [&](RowReader& r) {
            ObjectTimes o;
            o.id = r.Text(0);
            o.detected_at_s = r.OptionalDouble(1);
            o.ready_at_s = r.OptionalDouble(2);
            o.covered_at_s = r.OptionalDouble(3);
            m.objects.push_back(o);
          });
      !s.ok()) {
    return s;
  }
  if (absl::Status s = read_rows(
          "SELECT drone_id, explore_s, observe_s, auction_s, cover_s, "
          "distance_m FROM mission_drones WHERE mission_id = $1::bigint "
          "ORDER BY ord",
          "mission_drones",
          [&](RowReader& r) {
            DroneStats d;
            d.id = r.Integer<int>(0);
            d.explore_s = r.Double(1);
            d.observe_s = r.Double(2);
            d.auction_s = r.Double(3);
            d.cover_s = r.Double(4);
            d.distance_m = r.Double(5);
            m.drone_stats.push_back(d);
          });
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          read_rows("SELECT message_type, sent, delivered, dropped FROM "
                    "mission_messages WHERE mission_id = $1::bigint",
                    "mission_messages",
                    [&](RowReader& r) {
                      MessageCounts c;
                      const std::string type = r.Text(0);
                      c.sent = r.Integer<int64_t>(1);
                      c.delivered = r.Integer<int64_t>(2);
                      c.dropped = r.Integer<int64_t>(3);
                      m.messages_by_type[type] = c;
                    });
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          read_rows("SELECT drone_id, role, start_s, end_s FROM role_intervals "
                    "WHERE mission_id = $1::bigint ORDER BY ord",
                    "role_intervals",
                    [&](RowReader& r) {
                      RoleInterval ri;
                      ri.drone_id = r.Integer<int>(0);
                      ri.role = r.EnumValue<Role>(1, ParseRole);
                      ri.start_s = r.Double(2);
                      ri.end_s = r.Double(3);
                      m.role_intervals.push_back(ri);
                    });
      !s.ok()) {
    return s;
  }
  if (absl::Status s = read_rows(
          "SELECT group_id, drone_ids, object_id, partition_corners_m, tick, "
          "valid, reason FROM captures WHERE mission_id = $1::bigint "
          "ORDER BY ord",
          "captures",
          [&](RowReader& r) {
            Capture c;
            c.group_id = r.Integer<int64_t>(0);
            c.drone_ids = r.IntArray(1);
            c.object_id = r.Text(2);
            const std::vector<double> flat = r.DoubleArray(3);
            if (flat.size() != 12) {
              r.Bad(3, r.Raw(3), "expected 12 numbers (4 corners x 3)");
            } else {
              for (size_t i = 0; i < 12; ++i) {
                c.partition_corners_m[i / 3][i % 3] = flat[i];
              }
            }
            c.tick = r.Integer<int64_t>(4);
            c.valid = r.Bool(5);
            c.reason = r.Text(6);
            m.captures.push_back(std::move(c));
          });
      !s.ok()) {
    return s;
  }
  if (absl::Status s = read_rows(
          "SELECT drone_id, t_s, x_m, y_m, z_m, yaw_rad FROM trajectories "
          "WHERE mission_id = $1::bigint ORDER BY ord",
          "trajectories",
          [&](RowReader& r) {
            TrajectorySample t;
            t.drone_id = r.Integer<int>(0);
            t.t_s = r.Double(1);
            t.x_m = r.Double(2);
            t.y_m = r.Double(3);
            t.z_m = r.Double(4);
            t.yaw_rad = r.Double(5);
            m.trajectories.push_back(t);
          });
      !s.ok()) {
    return s;
  }
  return m;
}

absl::StatusOr<MissionPage> PgStore::ListMissions(const MissionFilter& f) {
  if (absl::Status s = f.Validate(); !s.ok()) return s;
  // One statement, one round trip: the count of the matching missions (and
  // of those newer than the page) and the page itself. The page's ids come
  // from an index-only scan (the pkey, or an index starting with the
  // filtered columns and ending in id), so a large offset skips index
  // entries, not rows; only the page's own rows are read from the table.
  // The WHERE clause names only placeholders; the values go as parameters.
  std::vector<std::string> where;
  Params params;
  auto bind = [&](absl::string_view condition, std::string value,
                  absl::string_view cast) {
    params.Add(std::move(value));
    where.push_back(absl::StrCat(condition, " $", params.size(), cast));
  };
  if (f.scenario) bind("m.scenario =", *f.scenario, "");
  if (f.variant) bind("m.variant =", std::string(VariantName(*f.variant)), "");
  if (f.k) bind("m.k =", absl::StrCat(*f.k), "::integer");
  if (f.drones) bind("m.drones =", absl::StrCat(*f.drones), "::integer");
  if (f.study) {
    // A constant for the planner (an InitPlan), so the (study_id, id) index
    // gives the page in id order.
    params.Add(*f.study);
    where.push_back(
        absl::StrCat("m.study_id = (SELECT id FROM studies WHERE name = $",
                     params.size(), ")"));
  }
  if (f.since)
    bind("m.started_at >=", FormatTimestamp(*f.since), "::timestamptz");
  const std::string filter =
      where.empty() ? "true" : absl::StrJoin(where, " AND ");
  // The page's position: missions newer than it (before_id) or than the
  // cursor (after_id; the page's own rows are subtracted below).
  std::string newer = "false";
  std::string cursor = "true";
  const char* direction = "DESC";
  if (f.before_id) {
    params.Add(absl::StrCat(*f.before_id));
    newer = absl::StrCat("m.id >= $", params.size(), "::bigint");
    cursor = absl::StrCat("m.id < $", params.size(), "::bigint");
  } else if (f.after_id) {
    params.Add(absl::StrCat(*f.after_id));
    newer = absl::StrCat("m.id > $", params.size(), "::bigint");
    cursor = newer;
    direction = "ASC";  // the `limit` oldest of the newer ones
  }
  // limit and offset are validated integers written into the text, so that
  // the prepared statement's plan knows them (a generic plan for
  // "LIMIT $n OFFSET $m" assumes a tenth of the table and picks sorts and
  // hash joins); every other value stays a parameter.
  const std::string sql = absl::StrCat(
      "SELECT t.total, t.newer, p.* FROM "
      "(SELECT count(*) AS total, count(*) FILTER (WHERE ",
      newer, ") AS newer FROM missions m WHERE ", filter,
      ") t LEFT JOIN LATERAL (SELECT ", kSummaryColumns,
      " FROM (SELECT m.id FROM missions m WHERE ", filter, " AND ", cursor,
      " ORDER BY m.id ", direction, " LIMIT ", f.limit, " OFFSET ", f.offset,
      ") page JOIN missions m ON m.id = page.id "
      "LEFT JOIN studies s ON s.id = m.study_id) p ON true "
      "ORDER BY p.id DESC");

  std::lock_guard lock(mutex_);
  if (absl::Status s = EnsureConnected(); !s.ok()) return s;
  absl::StatusOr<Result> res = ExecPrepared(
      conn_, prepared_, statements_prepared_, sql, params, "listing missions");
  if (!res.ok()) return res.status();
  MissionPage page;
  absl::Status status;
  for (int i = 0; i < res->rows(); ++i) {
    RowReader r(*res, i, "missions", 0, &status);
    if (i == 0) {
      page.total = r.Integer<int64_t>(0);
      page.newer = r.Integer<int64_t>(1);
    }
    // An empty page is one row of counts with a NULL mission.
    if (!r.IsNull(2)) page.missions.push_back(ReadSummary(r, 2));
    if (!status.ok()) return status;
  }
  if (f.after_id) {
    page.newer -= static_cast<int64_t>(page.missions.size());
  } else if (!f.before_id) {
    page.newer = f.offset;
  }
  return page;
}

absl::StatusOr<std::vector<StudyInfo>> PgStore::ListStudies() {
  std::lock_guard lock(mutex_);
  if (absl::Status s = EnsureConnected(); !s.ok()) return s;
  absl::StatusOr<Result> res = Exec(
      conn_,
      "SELECT s.name, (extract(epoch FROM s.created_at) * 1000000)::bigint, "
      "count(m.id), count(m.id) FILTER (WHERE m.completed) "
      "FROM studies s LEFT JOIN missions m ON m.study_id = s.id "
      "GROUP BY s.id ORDER BY s.created_at DESC, s.id DESC",
      Params(), "listing studies");
  if (!res.ok()) return res.status();
  std::vector<StudyInfo> out;
  absl::Status status;
  for (int i = 0; i < res->rows(); ++i) {
    RowReader r(*res, i, "studies", 0, &status);
    StudyInfo info;
    info.name = r.Text(0);
    info.created_at = FromMicros(r.Integer<int64_t>(1));
    info.missions = r.Integer<int64_t>(2);
    info.completed = r.Integer<int64_t>(3);
    if (!status.ok()) return status;
    out.push_back(std::move(info));
  }
  return out;
}

absl::StatusOr<StudySummary> PgStore::SummariseStudy(const std::string& name) {
  std::lock_guard lock(mutex_);
  if (absl::Status s = EnsureConnected(); !s.ok()) return s;
  absl::StatusOr<Result> found =
      Exec(conn_, "SELECT id FROM studies WHERE name = $1", Params().Add(name),
           "finding the study");
  if (!found.ok()) return found.status();
  if (found->rows() == 0) {
    return absl::NotFoundError(absl::StrCat("no study named '", name, "'"));
  }
  const std::string study_id(PQgetvalue(found->get(), 0, 0));
  constexpr const char* kOrder =
      "array_position(ARRAY['AD', 'OB', 'SB', 'FP'], variant)";
  absl::StatusOr<Result> cells = Exec(
      conn_,
      absl::StrCat("SELECT scenario, variant, k, drones, count(*), "
                   "count(*) FILTER (WHERE completed), "
                   "count(mission_time_s) FILTER (WHERE completed), "
                   "avg(mission_time_s) FILTER (WHERE completed), "
                   "stddev_samp(mission_time_s) FILTER (WHERE completed), "
                   "count(mean_delta_px_per_m) FILTER (WHERE completed), "
                   "avg(mean_delta_px_per_m) FILTER (WHERE completed), "
                   "stddev_samp(mean_delta_px_per_m) FILTER (WHERE completed), "
                   "count(*) FILTER (WHERE status = 'time_limit') "
                   "AS time_limit, "
                   "count(*) FILTER (WHERE status = 'incomplete_coverage') "
                   "AS incomplete_coverage, "
                   "count(*) FILTER (WHERE status = 'failed') AS failed, "
                   "count(*) FILTER (WHERE status = 'interrupted') "
                   "AS interrupted, "
                   "count(*) FILTER (WHERE collisions > 0) AS with_collision, "
                   "sum(collisions) AS collisions, "
                   "sum(collision_s) AS collision_s, "
                   "sum(separation_violations) AS separation_violations, "
                   "sum(object_distance_violations) "
                   "AS object_distance_violations "
                   "FROM missions WHERE study_id = $1::bigint "
                   "GROUP BY scenario, variant, k, drones "
                   "ORDER BY scenario COLLATE \"C\", ",
                   kOrder, ", k, drones")
          .c_str(),
      Params().Add(study_id), "summarising the study");
  if (!cells.ok()) return cells.status();
  StudySummary summary;
  summary.name = name;
  absl::Status status;
  for (int i = 0; i < cells->rows(); ++i) {
    RowReader r(*cells, i, "missions", 0, &status);
    StudyCell c;
    c.scenario = r.Text(0);
    c.variant = r.EnumValue<Variant>(1, ParseVariant);
    c.k = r.Integer<int>(2);
    c.drones = r.Integer<int>(3);
    c.runs = r.Integer<int64_t>(4);
    c.completed = r.Integer<int64_t>(5);
    c.mission_time_s = ReadStat(r, 6, 7, 8);
    c.mean_delta_px_per_m = ReadStat(r, 9, 10, 11);
    c.time_limit = r.Integer<int64_t>(12);
    c.incomplete_coverage = r.Integer<int64_t>(13);
    c.failed = r.Integer<int64_t>(14);
    c.interrupted = r.Integer<int64_t>(15);
    c.with_collision = r.Integer<int64_t>(16);
    c.collisions = r.Integer<int64_t>(17);
    c.collision_s = r.Double(18);
    c.separation_violations = r.Integer<int64_t>(19);
    c.object_distance_violations = r.Integer<int64_t>(20);
    if (!status.ok()) return status;
    summary.cells.push_back(std::move(c));
  }
  absl::StatusOr<Result> deltas = Exec(
      conn_,
      absl::StrCat("SELECT variant, count(mean_delta_px_per_m), "
                   "avg(mean_delta_px_per_m), stddev_samp(mean_delta_px_per_m) "
                   "FROM missions WHERE study_id = $1::bigint AND completed "
                   "GROUP BY variant ORDER BY ",
                   kOrder)
          .c_str(),
      Params().Add(study_id), "summarising δ by variant");
  if (!deltas.ok()) return deltas.status();
  for (int i = 0; i < deltas->rows(); ++i) {
    RowReader r(*deltas, i, "missions", 0, &status);
    VariantDelta d;
    d.variant = r.EnumValue<Variant>(0, ParseVariant);
    d.mean_delta_px_per_m = ReadStat(r, 1, 2, 3);
    if (!status.ok()) return status;
    summary.delta_by_variant.push_back(d);
  }
  return summary;
}

absl::StatusOr<bool> PgStore::HasRun(const std::string& study,
                                     const RunKey& key) {
  std::lock_guard lock(mutex_);
  if (absl::Status s = EnsureConnected(); !s.ok()) return s;
  absl::StatusOr<Result> res = Exec(
      conn_,
      "SELECT EXISTS (SELECT 1 FROM missions m JOIN studies s "
      "ON s.id = m.study_id WHERE s.name = $1 AND m.scenario = $2 AND "
      "m.variant = $3 AND m.k = $4::integer AND m.drones = $5::integer AND "
      "m.run_index = $6::integer)",
      Params()
          .Add(study)
          .Add(key.scenario)
          .Add(VariantName(key.variant))
          .Add(key.k)
          .Add(key.drones)
          .Add(key.run_index),
      "looking up the run");
  if (!res.ok()) return res.status();
  absl::Status status;
  RowReader r(*res, 0, "missions", 0, &status);
  const bool exists = r.Bool(0);
  if (!status.ok()) return status;
  return exists;
}

}  // namespace simcov::storage
