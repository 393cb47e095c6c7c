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

// "@HOST.tmp.PID.N", the suffix of write_file_atomic's temporaries: unique per
// machine, process and call; a file named ".NAME" + this is removed by remove_stale_temporaries once
// its process is gone.
std::string unique_temporary_suffix();

// Creates the directory (and its parents) if missing; throws std::runtime_error naming it on failure.
void ensure_directory(const std::string& dir);

// Removes the temporaries of write_file_atomic (".NAME@HOST.tmp.PID.N") that a killed process left in dir
// and its subdirectories down to `depth` levels: only files of exactly that pattern, of this machine
// (HOST: a sharded study's DIR may be shared by several), whose PID is neither this process nor a
// running one (a temporary of a live writer is never touched). Returns
// how many were removed; a missing dir is not an error.
int remove_stale_temporaries(const std::string& dir, int depth = 0);

// Makes dir ready for results before any work is done: creates it, proves that a file can be
// written, renamed and removed there, and removes stale temporaries (depth 2: DIR/<study>/runs).
// Throws std::runtime_error naming the directory and the reason when it is not usable.
void prepare_output_directory(const std::string& dir);

// Whole content of a text file; throws std::runtime_error naming the path when it cannot be read.
std::string read_file(const std::string& path);

}  // namespace frugal::experiment
