// The `twopass` subcommands; each returns the process exit code.
#pragma once

#include <string>
#include <vector>

#include "cli/options.h"
#include "core/cancel.h"

namespace twopass::cli {

int runRender(const RenderOptions& options, CancelToken& cancel);
int runPassOne(const PassOneCommandOptions& options, CancelToken& cancel);
int runInfo(const InfoOptions& options);
int runCompare(const CompareOptions& options);
int runFarm(const std::vector<std::string>& args);  // parses its own options (cli/farm_options.h)
int runReport(const ReportOptions& options);

}  // namespace twopass::cli
