// simcov: the command researchers use — run missions and studies, query past
// missions, check scenarios, ask for constellations remotely.
#include <CLI/CLI.hpp>

#include "cli/compare_cmd.h"
#include "cli/constellation_cmd.h"
#include "cli/dashboard_cmd.h"
#include "cli/db_cmd.h"
#include "cli/missions_cmd.h"
#include "cli/report_cmd.h"
#include "cli/run_cmd.h"
#include "cli/scenario_cmd.h"
#include "cli/sweep_cmd.h"

int main(int argc, char** argv) {
  CLI::App app{
      "simcov: decentralized multi-drone simultaneous coverage (Mazdin & "
      "Rinner)"};
  app.require_subcommand(1);
  simcov::cli::AddRunCommand(app);
  simcov::cli::AddSweepCommand(app);
  simcov::cli::AddReportCommand(app);
  simcov::cli::AddCompareCommand(app);
  simcov::cli::AddMissionsCommands(app);
  simcov::cli::AddDashboardCommand(app);
  simcov::cli::AddScenarioCommands(app);
  simcov::cli::AddConstellationCommand(app);
  simcov::cli::AddDbCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return 0;
}
