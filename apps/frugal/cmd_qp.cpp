#include "commands.hpp"
namespace frugal::cli {
void add_qp_commands(CLI::App& app, Action& action) { (void)app; (void)action; }
}  // namespace frugal::cli
