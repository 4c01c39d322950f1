# The paper's study (Sec. 5): sweep planning and execution with resume, the
# report (CSV, SVG figures, claim verdicts). Runs missions through a seam,
# so it depends on storage only; the simcov commands wire RunMission in.
add_library(simcov_study sweep.cc report.cc claims.cc svg.cc compare.cc)
add_library(simcov::study ALIAS simcov_study)
target_link_libraries(
  simcov_study
  PUBLIC simcov::storage absl::status absl::statusor absl::strings
  PRIVATE absl::str_format absl::time nlohmann_json::nlohmann_json
          Threads::Threads)
target_compile_definitions(
  simcov_study
  PRIVATE SIMCOV_DEFAULT_SCENARIO_DIR="${SIMCOV_SOURCE_DIR}/scenarios")

simcov_add_test(study_sweep_test SOURCES sweep_test.cc LIBS simcov::study)
simcov_add_test(study_svg_test SOURCES svg_test.cc LIBS simcov::study)
simcov_add_test(study_report_test SOURCES report_test.cc
                LIBS simcov::study simcov::storage_testing LABELS postgres)
simcov_add_test(study_claims_test SOURCES claims_test.cc LIBS simcov::study)
simcov_add_test(study_compare_test SOURCES compare_test.cc LIBS simcov::study)
