#pragma once
// What the C++ tests share: a temporary folder, reading files and the repository's
// scenarios, replacing text in a scenario, and child processes that are always reaped.
// No DDS here: the math tests link this too.

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace swarm::test_support {

/// A fresh folder under /tmp, removed with everything in it when the object goes.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "swarm_test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  /// Writes `text` to path()/name; returns the file's path.
  std::string Write(const std::string& name, const std::string& text) const;

 private:
  std::string path_;
};

/// The whole file, or "" if it cannot be read.
std::string ReadAll(const std::string& path);
/// SWARM_SOURCE_DIR/config/NAME (NAME e.g. "table1_hexagon.yaml").
std::string ConfigPath(const std::string& name);
/// The text of ConfigPath(name); an empty file or a missing one fails the calling test.
std::string ConfigText(const std::string& name);
/// `text` with its single occurrence of `from` replaced by `to`; fails the calling test
/// when `from` does not occur exactly once (a base text edited under a test).
std::string With(const std::string& text, const std::string& from, const std::string& to);

/// How a child process ended.
struct ChildResult {
  bool started = false;
  bool timed_out = false;  ///< killed at the deadline
  int exit_code = -1;      ///< -1 unless it exited normally
  std::string out;         ///< captured stdout (when asked for)
  std::string err;         ///< captured stderr (when asked for)
};

/// Runs argv[0] (a path) with argv, stdin from /dev/null, stdout and stderr captured in
/// `capture_dir`, killed after `timeout`. Always reaped.
ChildResult RunChild(const std::vector<std::string>& argv, const std::string& capture_dir,
                     std::chrono::milliseconds timeout);

/// A child running in the background (stdout to /dev/null, stderr inherited): stopped
/// with SIGTERM, then SIGKILL after a grace period, by its PID, when the object goes.
class BackgroundChild {
 public:
  explicit BackgroundChild(const std::vector<std::string>& argv);
  ~BackgroundChild();
  BackgroundChild(const BackgroundChild&) = delete;
  BackgroundChild& operator=(const BackgroundChild&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  /// SIGTERM, wait up to `grace`, then SIGKILL. Returns the exit status, or -1 if it did
  /// not exit normally (killed, or never started).
  int Stop(std::chrono::milliseconds grace = std::chrono::seconds(10));

 private:
  pid_t pid_ = -1;
};

}  // namespace swarm::test_support
