#pragma once
// Small file helpers for results that must never be seen half-written (interrupted runs, parallel
// studies): the content goes to a temporary file in the destination's directory, then rename(2)
// replaces the destination atomically (same file system, so the rename cannot degrade to a copy).
#include <string>
#include <string_view>

namespace frugal::experiment {

// Writes content to path atomically; creates missing parent directories. Throws std::runtime_error
// naming the path when the directory, the temporary file or the rename fails.
void write_file_atomic(const std::string& path, std::string_view content);

// Creates the directory (and its parents) if missing; throws std::runtime_error naming it on failure.
void ensure_directory(const std::string& dir);

// Whole content of a text file; throws std::runtime_error naming the path when it cannot be read.
std::string read_file(const std::string& path);

}  // namespace frugal::experiment
