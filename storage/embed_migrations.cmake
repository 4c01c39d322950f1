# Writes a C++ source holding the SQL migrations, so the binary carries its
# schema. Run as: cmake -DOUT=<file.cc> -DSQL_FILES=<a.sql;b.sql> -P this.
# Each file is named NNNN_description.sql; NNNN is its schema version.
set(body "")
set(table "")
set(index 0)
foreach(file IN LISTS SQL_FILES)
  get_filename_component(name "${file}" NAME_WE)
  if(NOT name MATCHES "^([0-9]+)_[a-z0-9_]+$")
    message(FATAL_ERROR "migration file name must be NNNN_description.sql: ${file}")
  endif()
  math(EXPR version "${CMAKE_MATCH_1}")
  file(READ "${file}" hex HEX)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
  string(APPEND body "constexpr char kSql${index}[] = {${bytes} '\\0'};\n")
  string(APPEND table "      {${version}, \"${name}\", {kSql${index}, sizeof(kSql${index}) - 1}},\n")
  math(EXPR index "${index} + 1")
endforeach()
file(WRITE "${OUT}.tmp" "// Generated from storage/migrations/*.sql by embed_migrations.cmake.
#include \"storage/migrations.h\"

namespace simcov::storage {
namespace {
${body}}  // namespace

const std::vector<Migration>& EmbeddedMigrations() {
  static const std::vector<Migration> kMigrations = {
${table}  };
  return kMigrations;
}

}  // namespace simcov::storage
")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
