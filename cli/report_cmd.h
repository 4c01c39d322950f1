// `simcov report`: CSV tables, SVG figures and report.md (one verdict per
// claim of the paper's Sec. 5.2) of one stored study.
#ifndef SIMCOV_CLI_REPORT_CMD_H_
#define SIMCOV_CLI_REPORT_CMD_H_

namespace CLI {
class App;
}

namespace simcov::cli {

void AddReportCommand(CLI::App& app);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_REPORT_CMD_H_
