// dtgrasp — the command-line front end: one binary, one subcommand per task.
// Errors: one line on stderr ("dtgrasp: error: ..."), exit code 1; usage errors exit 2.

#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"dtgrasp — grasp planning via decomposition trees", "dtgrasp"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "dtgrasp 0.1.0");
  dtgrasp::cli::RegisterInspect(app);
  dtgrasp::cli::RegisterMakeObject(app);
  dtgrasp::cli::RegisterMakeScene(app);
  dtgrasp::cli::RegisterDecompose(app);
  dtgrasp::cli::RegisterQuality(app);
  dtgrasp::cli::RegisterEvaluate(app);
  dtgrasp::cli::RegisterPlan(app);
  dtgrasp::cli::RegisterSubmit(app);
  dtgrasp::cli::RegisterStatus(app);
  dtgrasp::cli::RegisterResult(app);
  dtgrasp::cli::RegisterCancel(app);
  dtgrasp::cli::RegisterWorkers(app);
  dtgrasp::cli::RegisterMonitor(app);
  dtgrasp::cli::RegisterUp(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const dtgrasp::cli::ExitCode& e) {
    return e.code;
  } catch (const std::exception& e) {
    std::cerr << "dtgrasp: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
