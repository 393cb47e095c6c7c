#include "commands.hpp"
namespace frugal::cli {
void add_render_command(CLI::App& app, Action& action) { (void)app; (void)action; }
}  // namespace frugal::cli
