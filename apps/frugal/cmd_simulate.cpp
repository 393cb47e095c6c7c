#include "commands.hpp"
namespace frugal::cli {
void add_simulate_command(CLI::App& app, Action& action) { (void)app; (void)action; }
}  // namespace frugal::cli
