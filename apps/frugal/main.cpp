// frugal — command-line entry point. Subcommands live in cmd_*.cpp.
#include <cstdio>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"frugal: QP-based whole-body control of a humanoid that spends computation only where motion accuracy needs it"};
  app.require_subcommand(1);
  frugal::cli::Action action;
  frugal::cli::add_qp_commands(app, action);
  frugal::cli::add_render_command(app, action);
  frugal::cli::add_simulate_command(app, action);
  frugal::cli::add_study_command(app, action);
  frugal::cli::add_tune_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return action ? action() : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "frugal: error: %s\n", e.what());
    return 2;
  }
}
