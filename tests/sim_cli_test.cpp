// Runs the swarm-sim executable as a user would: exit codes, stderr, and the files it
// writes (or does not write) to --out.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>  // mkdtemp
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;

constexpr auto kRunTimeout = std::chrono::seconds(60);

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string FirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

// Replaces the single occurrence of `from` in `text`.
std::string With(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t pos = text.find(from);
  if (pos == std::string::npos || text.find(from, pos + 1) != std::string::npos) {
    ADD_FAILURE() << "'" << from << "' must occur exactly once";
    return text;
  }
  return text.substr(0, pos) + to + text.substr(pos + from.size());
}

class TempDir {
 public:
  TempDir() {
    std::string tmpl = "/tmp/swarm_sim_cli_test.XXXXXX";
    if (mkdtemp(tmpl.data()) != nullptr) path_ = tmpl;
  }
  ~TempDir() {
    if (!path_.empty()) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string file = path_ + "/" + name;
    std::ofstream(file) << text;
    return file;
  }

 private:
  std::string path_;
};

struct RunResult {
  bool started = false;
  bool timed_out = false;
  int exit_code = -1;  ///< -1 unless the child exited normally
  std::string out;
  std::string err;
};

// Runs swarm-sim with `args`, stdout and stderr captured to files in `log_dir`, killed
// after kRunTimeout.
RunResult RunSim(const std::vector<std::string>& args, const std::string& log_dir) {
  RunResult r;
  const std::string out_file = log_dir + "/stdout.txt";
  const std::string err_file = log_dir + "/stderr.txt";
  std::vector<std::string> argv_strings = {SWARM_SIM_EXE};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_file.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, SWARM_SIM_EXE, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return r;
  r.started = true;

  const auto deadline = std::chrono::steady_clock::now() + kRunTimeout;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0) return r;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!r.timed_out && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  r.out = ReadAll(out_file);
  r.err = ReadAll(err_file);
  return r;
}

std::string Table1() {
  const std::string text = ReadAll(std::string(SWARM_SOURCE_DIR) + "/config/table1_hexagon.yaml");
  EXPECT_FALSE(text.empty());
  return text;
}

bool IsEmptyDir(const std::string& dir) { return fs::is_directory(dir) && fs::is_empty(dir); }

// ---------------------------------------------------------------- invalid scenarios

TEST(SimCli, InvalidValueExitsTwoAndWritesNothing) {
  TempDir tmp;
  ASSERT_FALSE(tmp.path().empty());
  const std::string scenario = tmp.Write("bad.yaml", With(Table1(), "dt: 0.001", "dt: -1"));
  const std::string out = tmp.path() + "/run";

  const RunResult r = RunSim({scenario, "--out", out, "--no-plots"}, tmp.path());
  ASSERT_TRUE(r.started);
  ASSERT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(scenario + ":5:5: dt = -1: must be > 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("swarm-sim: invalid scenario, nothing written"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "the --out folder was created";
}

TEST(SimCli, AllErrorsAreReportedAndAnExistingOutFolderStaysEmpty) {
  TempDir tmp;
  ASSERT_FALSE(tmp.path().empty());
  std::string text = With(Table1(), "{x: 12, y: -56, theta: -0.7, v: 10}",
                          "{x: 12, y: -56, theta: -0.7, v: .nan}");
  text = With(text, "formation: hexagon", "formation: hexagn");
  const std::string scenario = tmp.Write("bad.yaml", text);
  const std::string out = tmp.path() + "/run";
  fs::create_directory(out);

  const RunResult r = RunSim({scenario, "--out", out}, tmp.path());
  ASSERT_TRUE(r.started);
  ASSERT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(scenario + ":25:37: agents[3].v = .nan: must be finite"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(scenario + ":28:12: formation = hexagn: unknown formation"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(IsEmptyDir(out)) << "files were written to --out";
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(SimCli, MissingScenarioFileExitsTwo) {
  TempDir tmp;
  ASSERT_FALSE(tmp.path().empty());
  const std::string scenario = tmp.path() + "/does_not_exist.yaml";
  const std::string out = tmp.path() + "/run";

  const RunResult r = RunSim({scenario, "--out", out, "--no-plots"}, tmp.path());
  ASSERT_TRUE(r.started);
  ASSERT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(scenario + ": cannot open file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// ---------------------------------------------------------------- a valid run

TEST(SimCli, ShortTable1RunWritesTheOutputs) {
  TempDir tmp;
  ASSERT_FALSE(tmp.path().empty());
  const std::string scenario =
      tmp.Write("short.yaml", With(Table1(), "duration: 60", "duration: 2"));
  const std::string out = tmp.path() + "/run";

  const RunResult r = RunSim({scenario, "--out", out, "--no-plots"}, tmp.path());
  ASSERT_TRUE(r.started);
  ASSERT_FALSE(r.timed_out);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const std::string agents = out + "/agents.csv";
  const std::string leaders = out + "/leaders.csv";
  const std::string summary = out + "/summary.json";
  ASSERT_TRUE(fs::exists(agents));
  ASSERT_TRUE(fs::exists(leaders));
  ASSERT_TRUE(fs::exists(summary));
  EXPECT_EQ(FirstLine(agents), "t,agent,x,y,theta,v,omega,u,e_l,e_theta,pos_err,mode");
  EXPECT_EQ(FirstLine(leaders), "t,vl1_x,vl1_y,vl2_x,vl2_y,frame_angle,path_heading,speed");
  const std::string json = ReadAll(summary);
  EXPECT_NE(json.find("\"scenario\""), std::string::npos) << json;
  EXPECT_NE(json.find("table1_hexagon"), std::string::npos) << json;

  // Every agents.csv row has the header's 12 fields, and all six agents are recorded.
  std::ifstream in(agents);
  std::string line;
  std::getline(in, line);
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    std::size_t fields = 1;
    for (char c : line) fields += c == ',' ? 1 : 0;
    EXPECT_EQ(fields, 12u) << line;
    if (fields != 12u) break;
  }
  EXPECT_GE(rows, 6u);
  EXPECT_EQ(rows % 6, 0u);
  std::ifstream lin(leaders);
  std::size_t leader_rows = 0;
  std::getline(lin, line);
  while (std::getline(lin, line)) ++leader_rows;
  EXPECT_EQ(leader_rows * 6, rows) << "one leaders.csv row per recorded tick";

  // --no-plots: no PNGs.
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_NE(entry.path().extension(), ".png") << entry.path();
  }
}

}  // namespace
