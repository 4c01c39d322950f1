# Mission storage: the record, its JSON form, the store interface and its
# PostgreSQL implementation (libpq), migrations, the embedded cluster, the
# spool. Only this folder includes libpq-fe.h.

# Migrations, in version order; each is compiled into the binary.
set(SIMCOV_MIGRATIONS
    ${CMAKE_CURRENT_SOURCE_DIR}/migrations/0001_initial.sql
    ${CMAKE_CURRENT_SOURCE_DIR}/migrations/0002_list_indexes.sql
    ${CMAKE_CURRENT_SOURCE_DIR}/migrations/0003_truth_and_safety.sql)
set(SIMCOV_MIGRATIONS_CC ${CMAKE_CURRENT_BINARY_DIR}/migrations_embedded.cc)
add_custom_command(
  OUTPUT ${SIMCOV_MIGRATIONS_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SIMCOV_MIGRATIONS_CC}
          "-DSQL_FILES=${SIMCOV_MIGRATIONS}" -P
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${SIMCOV_MIGRATIONS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding storage migrations"
  VERBATIM)

add_library(
  simcov_storage
  mission.cc
  mission_json.cc
  pg_store.cc
  embedded_cluster.cc
  spool.cc
  open_store.cc
  ${SIMCOV_MIGRATIONS_CC})
add_library(simcov::storage ALIAS simcov_storage)
target_link_libraries(
  simcov_storage
  PUBLIC absl::status absl::statusor absl::strings nlohmann_json::nlohmann_json
  PRIVATE PostgreSQL::PostgreSQL absl::str_format absl::time spdlog::spdlog)
target_compile_definitions(
  simcov_storage PRIVATE SIMCOV_DEFAULT_VAR_DIR="${SIMCOV_SOURCE_DIR}/var")

# Test and benchmark support: a throwaway cluster and sample records.
add_library(simcov_storage_testing testing/test_cluster.cc
                                   testing/sample_mission.cc)
add_library(simcov::storage_testing ALIAS simcov_storage_testing)
target_link_libraries(
  simcov_storage_testing
  PUBLIC simcov::storage
  PRIVATE PostgreSQL::PostgreSQL absl::str_format)

simcov_add_test(storage_mission_test SOURCES mission_test.cc mission_json_test.cc
                LIBS simcov::storage simcov::storage_testing)
simcov_add_test(storage_pg_store_test SOURCES pg_store_test.cc
                LIBS simcov::storage simcov::storage_testing
                     PostgreSQL::PostgreSQL LABELS postgres)
simcov_add_test(storage_cluster_spool_test SOURCES embedded_cluster_test.cc
                spool_test.cc LIBS simcov::storage simcov::storage_testing
                LABELS postgres)
