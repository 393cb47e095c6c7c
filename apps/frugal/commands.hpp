#pragma once
// Each subcommand family registers itself on the CLI; main.cpp only wires them together.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "experiment/run.hpp"

namespace frugal::cli {
// A registered subcommand's action runs after parsing; exceptions become "frugal: error: …" and exit 2.
using Action = std::function<int()>;
void add_qp_commands(CLI::App& app, Action& action);        // frugal qp solve|replay   (cmd_qp.cpp)
void add_render_command(CLI::App& app, Action& action);     // frugal render            (cmd_render.cpp)
void add_simulate_command(CLI::App& app, Action& action);   // frugal simulate          (cmd_simulate.cpp)
void add_study_command(CLI::App& app, Action& action);      // frugal study             (cmd_study.cpp)
void add_tune_command(CLI::App& app, Action& action);       // frugal tune              (cmd_tune.cpp)
// A --config file (the run configuration JSON of docs/controller.md); errors name the file and the key.
}  // namespace frugal::cli
