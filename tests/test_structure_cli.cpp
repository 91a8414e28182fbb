// `hhcsim modes` end to end: the JSON contract (docs/contracts.md) agrees with the library,
// the CSV is complete and written through a temporary name, and output is deterministic.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/structure/modes.hpp"

namespace {

// Runs hhcsim with the words of `args` (split at spaces; no shell) and returns its stdout; stderr
// is discarded.
std::string run(const std::string& args, int* rc) {
  std::vector<std::string> words = {std::string(HHC_BIN_DIR) + "/hhcsim"};
  std::istringstream in(args);
  for (std::string w; in >> w;) words.push_back(w);
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  int fd[2];
  *rc = -1;
  if (::pipe(fd) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fd[1], STDOUT_FILENO);
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) ::dup2(devnull, STDERR_FILENO);
    ::close(fd[0]);
    ::close(fd[1]);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fd[1]);
  std::string out;
  char buf[4096];
  ssize_t n = 0;
  while ((n = ::read(fd[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  ::close(fd[0]);
  int status = 0;
  if (pid > 0 && ::waitpid(pid, &status, 0) == pid) *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

const std::string kSoft = std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml";

}  // namespace

TEST(structure_cli, ModesJsonMatchesLibrary) {
  int rc = -1;
  const std::string out = run("modes " + kSoft + " --json", &rc);
  ASSERT_EQ(rc, 0);
  const auto j = nlohmann::json::parse(out);
  const hhc::analysis::RotorAnalysis rotor(hhc::load_case(kSoft));
  const auto& ms = *rotor.modes(0.0, 5, 6);
  ASSERT_EQ(j.at("modes").size(), 6u);
  for (int i = 0; i < 6; ++i) {
    const auto& m = j.at("modes").at(static_cast<std::size_t>(i));
    EXPECT_EQ(m.at("index").get<int>(), i + 1);
    EXPECT_DOUBLE_EQ(m.at("frequency_per_rev").get<double>(), ms.mode(i).frequency_per_rev);  // same computation
    EXPECT_EQ(m.at("dominant").get<std::string>(), hhc::structure::to_string(ms.mode(i).dominant));
  }
  const auto& u = j.at("uncoupled_fundamental_per_rev");
  EXPECT_NEAR(u.at("lag").get<double>(), 0.735, 1e-9);  // section 7.1 targets, bisection tolerance
  EXPECT_NEAR(u.at("flap").get<double>(), 1.123, 1e-9);
  EXPECT_NEAR(u.at("torsion").get<double>(), 3.17, 1e-9);
  // Byte-identical from run to run (docs/contracts.md).
  EXPECT_EQ(run("modes " + kSoft + " --json", &rc), out);
}

TEST(structure_cli, CsvIsCompleteAndNoTemporaryIsLeft) {
  const auto dir = std::filesystem::temp_directory_path() / ("hhc_structure_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto csv = dir / "modes.csv";
  int rc = -1;
  run("modes " + kSoft + " --csv " + csv.string() + " --stations 11", &rc);
  ASSERT_EQ(rc, 0);
  std::ifstream in(csv);
  std::string line;
  int lines = 0;
  std::getline(in, line);
  EXPECT_EQ(line, "mode,frequency_per_rev,dominant,x,v,v_x,v_xx,w,w_x,w_xx,phi,phi_x");
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 6 * 11);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);  // only modes.csv: the temporary was renamed
  std::filesystem::remove_all(dir);
}

TEST(structure_cli, BadInputExitsTwo) {
  int rc = -1;
  run("modes /nonexistent/case.toml --json", &rc);
  EXPECT_EQ(rc, 2);
  run("modes " + kSoft + " --elements 1", &rc);
  EXPECT_EQ(rc, 2);
  run("modes", &rc);  // missing positional
  EXPECT_EQ(rc, 2);
}
