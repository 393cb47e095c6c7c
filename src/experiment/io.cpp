#include "experiment/io.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace frugal::experiment {

namespace fs = std::filesystem;

void ensure_directory(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory '" + dir + "': " + ec.message());
  if (!fs::is_directory(dir)) throw std::runtime_error("'" + dir + "' exists and is not a directory");
}

namespace {
// This machine's name as a file-name part ("@host"): the writers of several machines share DIR when a
// study is sharded over a cluster, and their PIDs say nothing about each other.
const std::string& host_tag() {
  static const std::string tag = [] {
    char name[256] = {};
    if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return std::string("@localhost");
    std::string t = "@";
    for (const char* c = name; *c; ++c) t += (std::isalnum(static_cast<unsigned char>(*c)) || *c == '-') ? *c : '_';
    return t;
  }();
  return tag;
}
std::atomic<unsigned long> temporary_counter{0};
}  // namespace

std::string unique_temporary_suffix() {
  return host_tag() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(temporary_counter.fetch_add(1));
}

void write_file_atomic(const std::string& path, std::string_view content) {
  if (path.empty()) throw std::runtime_error("write_file_atomic: empty path");
  const fs::path target(path);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  ensure_directory(parent.string());
  // Unique per machine, process and call (".NAME@HOST.tmp.PID.N"), so no two writers share a temporary.
  const std::string tmp = (parent / ("." + target.filename().string() + unique_temporary_suffix())).string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create '" + tmp + "': " + std::strerror(errno));
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error("cannot write '" + tmp + "': " + std::strerror(err));
    }
    p += w;
    left -= static_cast<std::size_t>(w);
  }
  // fsync before rename: after a crash the destination holds either the old or the new content.
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot flush '" + tmp + "': " + std::strerror(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(err));
  }
}

namespace {

// ".NAME.tmp.PID.N" → PID (> 0), or 0 when the name is not a write_file_atomic temporary.
long temporary_pid(const std::string& name) {
  if (name.size() < 2 || name[0] != '.') return 0;
  const auto n_dot = name.rfind('.');
  if (n_dot == std::string::npos || n_dot + 1 == name.size()) return 0;
  const auto pid_dot = name.rfind('.', n_dot - 1);
  if (pid_dot == std::string::npos || pid_dot + 1 == n_dot) return 0;
  const std::string tmp = ".tmp";
  if (pid_dot < tmp.size() + 1 || name.compare(pid_dot - tmp.size(), tmp.size(), tmp) != 0) return 0;
  auto digits = [&](std::size_t from, std::size_t to) {
    if (from >= to || to - from > 18) return false;
    for (std::size_t i = from; i < to; ++i)
      if (name[i] < '0' || name[i] > '9') return false;
    return true;
  };
  if (!digits(pid_dot + 1, n_dot) || !digits(n_dot + 1, name.size())) return 0;
  return std::stol(name.substr(pid_dot + 1, n_dot - pid_dot - 1));
}

// A temporary of another machine (".NAME@OTHER.tmp.PID.N"): its PID is not ours to check. Names
// without a host part are this machine's (as written before hosts were named).
bool other_host(const std::string& name) {
  const auto tmp = name.rfind(".tmp.");
  const auto at = name.rfind('@', tmp);
  return at != std::string::npos && name.compare(at, tmp - at, host_tag()) != 0;
}

bool process_exists(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

}  // namespace

int remove_stale_temporaries(const std::string& dir, int depth) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  if (ec) return 0;
  int removed = 0;
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    const fs::directory_entry& e = *it;
    if (e.is_symlink(ec)) continue;
    if (e.is_directory(ec)) {
      if (depth > 0) removed += remove_stale_temporaries(e.path().string(), depth - 1);
      continue;
    }
    const long pid = temporary_pid(e.path().filename().string());
    if (pid <= 0 || other_host(e.path().filename().string()) || pid == ::getpid() || process_exists(pid) ||
        !e.is_regular_file(ec))
      continue;
    if (fs::remove(e.path(), ec)) ++removed;
  }
  return removed;
}

void prepare_output_directory(const std::string& dir) {
  if (dir.empty()) throw std::runtime_error("output directory: empty path");
  try {
    ensure_directory(dir);
    const std::string probe = (fs::path(dir) / (".frugal-write-probe" + host_tag() + "." + std::to_string(::getpid()) +
                                                 "." + std::to_string(temporary_counter.fetch_add(1))))
                                  .string();
    write_file_atomic(probe, "probe\n");
    if (::unlink(probe.c_str()) != 0) throw std::runtime_error("cannot remove '" + probe + "': " + std::strerror(errno));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("output directory '" + dir + "' is not usable: " + e.what());
  }
  remove_stale_temporaries(dir, 2);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw std::runtime_error("error reading '" + path + "'");
  return ss.str();
}

}  // namespace frugal::experiment
