#pragma once
// Where frugal's robot models (models/<robot>/robot.json) are, found at run time so that the same
// library works from its build tree and from an install (cmake --install, any --prefix).
#include <string>

namespace frugal::model {

// The first of these that is a directory:
//   1. $FRUGAL_MODELS_DIR (the user's override; used as given, even if it does not exist, so that a
//      wrong override is an error rather than silently replaced);
//   2. <directory of the running program>/../share/frugal/models (the installed CLI, programs
//      installed next to it, a relocated prefix);
//   3. the source tree's models/ this library was built from (the build tree, frugal's tests);
//   4. <install prefix configured at build time>/share/frugal/models.
// When none exists, the source tree's path (so that the error names a path).
std::string models_dir();

}  // namespace frugal::model
