#pragma once
// `dtgrasp` subcommands. Each Register* adds one subcommand to the app; its callback
// does the work through the libraries and throws on failure (main prints one line).

#include <CLI/CLI.hpp>

namespace dtgrasp::cli {

void RegisterInspect(CLI::App& app);
void RegisterMakeObject(CLI::App& app);
void RegisterDecompose(CLI::App& app);
void RegisterQuality(CLI::App& app);
void RegisterEvaluate(CLI::App& app);
void RegisterPlan(CLI::App& app);

}  // namespace dtgrasp::cli
