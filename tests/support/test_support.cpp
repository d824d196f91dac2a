#include "tests/support/test_support.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace swarm::test_support {

TempDir::TempDir(const std::string& prefix) {
  std::string tmpl = "/tmp/" + prefix + ".XXXXXX";
  if (mkdtemp(tmpl.data()) != nullptr) path_ = tmpl;
  EXPECT_FALSE(path_.empty()) << "mkdtemp failed for " << tmpl;
}

TempDir::~TempDir() {
  if (path_.empty()) return;
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string TempDir::Write(const std::string& name, const std::string& text) const {
  const std::string file = path_ + "/" + name;
  std::ofstream(file) << text;
  return file;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string ConfigPath(const std::string& name) {
  return std::string(SWARM_SOURCE_DIR) + "/config/" + name;
}

std::string ConfigText(const std::string& name) {
  const std::string text = ReadAll(ConfigPath(name));
  EXPECT_FALSE(text.empty()) << ConfigPath(name) << ": missing or empty";
  return text;
}

std::string With(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t pos = text.find(from);
  if (pos == std::string::npos || text.find(from, pos + 1) != std::string::npos) {
    ADD_FAILURE() << "'" << from << "' must occur exactly once in the base text";
    return text;
  }
  return text.substr(0, pos) + to + text.substr(pos + from.size());
}

namespace {

pid_t Spawn(const std::vector<std::string>& args, const std::string& out_file,
            const std::string& err_file) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO,
                                   out_file.empty() ? "/dev/null" : out_file.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!err_file.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
  }
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Waits for `pid` until `deadline`; kills it there. Returns (timed out, wait status).
std::pair<bool, int> WaitUntil(pid_t pid, std::chrono::steady_clock::time_point deadline) {
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) return {false, status};
    if (done < 0) return {false, -1};
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return {true, status};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int ExitCode(int status) { return status >= 0 && WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

}  // namespace

ChildResult RunChild(const std::vector<std::string>& argv, const std::string& capture_dir,
                     std::chrono::milliseconds timeout) {
  ChildResult r;
  const std::string out_file = capture_dir + "/stdout.txt";
  const std::string err_file = capture_dir + "/stderr.txt";
  const pid_t pid = Spawn(argv, out_file, err_file);
  if (pid <= 0) return r;
  r.started = true;
  const auto [timed_out, status] = WaitUntil(pid, std::chrono::steady_clock::now() + timeout);
  r.timed_out = timed_out;
  if (!timed_out) r.exit_code = ExitCode(status);
  r.out = ReadAll(out_file);
  r.err = ReadAll(err_file);
  return r;
}

BackgroundChild::BackgroundChild(const std::vector<std::string>& argv)
    : pid_(Spawn(argv, "", "")) {}

BackgroundChild::~BackgroundChild() { Stop(std::chrono::seconds(2)); }

int BackgroundChild::Stop(std::chrono::milliseconds grace) {
  if (pid_ <= 0) return -1;
  kill(pid_, SIGTERM);
  const auto [timed_out, status] = WaitUntil(pid_, std::chrono::steady_clock::now() + grace);
  pid_ = -1;
  return timed_out ? -1 : ExitCode(status);
}

}  // namespace swarm::test_support
