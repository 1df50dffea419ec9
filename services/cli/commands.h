#pragma once
// `dtgrasp` subcommands. Each Register* adds one subcommand to the app; its callback
// does the work through the libraries and throws on failure (main prints one line).

#include <CLI/CLI.hpp>

namespace dtgrasp::cli {

void RegisterInspect(CLI::App& app);
void RegisterMakeObject(CLI::App& app);
void RegisterMakeScene(CLI::App& app);
void RegisterDecompose(CLI::App& app);
void RegisterQuality(CLI::App& app);
void RegisterEvaluate(CLI::App& app);
void RegisterPlan(CLI::App& app);
// The pipeline's commands (DDS): submit a job, follow it, cancel it, start the services.
void RegisterSubmit(CLI::App& app);
void RegisterStatus(CLI::App& app);
void RegisterResult(CLI::App& app);
void RegisterCancel(CLI::App& app);
void RegisterWorkers(CLI::App& app);
void RegisterMonitor(CLI::App& app);
void RegisterUp(CLI::App& app);

/// Thrown by a subcommand that ends with an exit code of its own and has said why
/// (e.g. 130: interrupted); main returns `code`.
struct ExitCode {
  int code = 0;
};

}  // namespace dtgrasp::cli
