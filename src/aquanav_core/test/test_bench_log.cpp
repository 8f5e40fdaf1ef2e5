// End-to-end test of aquanav_bench (docs/cli.md, scripts/bench): run the built binary on two small
// scenes, convert its OMPL logs with Debian's ompl_benchmark_statistics and check the Planner
// Arena database: one experiment per scene, one planner block per planner, the runs, and the
// extra columns "min clearance" and "corrections".
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;

#ifndef AQUANAV_BENCH_BIN
#error "AQUANAV_BENCH_BIN (path of the built aquanav_bench) must be defined by CMake"
#endif

/// Runs a shell command, returns its stdout; *status gets the exit status.
std::string run(const std::string& command, int* status) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    *status = -1;
    return out;
  }
  std::array<char, 4096> buf;
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int rc = pclose(pipe);
  *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return out;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

class BenchLog : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("aquanav_test_bench_log_" + std::to_string(static_cast<long>(getpid())));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "scenes");
    const fs::path data = fs::path(AQUANAV_SOURCE_DIR) / "test" / "data" / "ompl";
    for (const char* s : {"two_walls.yaml", "pillars.yaml"}) {
      fs::copy_file(data / s, dir_ / "scenes" / s);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(BenchLog, LogsConvertToAPlannerArenaDatabase) {
  if (std::system("command -v ompl_benchmark_statistics >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "ompl_benchmark_statistics (Debian ompl-demos) not installed";
  }
  const fs::path logs = dir_ / "logs";
  int status = 0;
  const std::string table =
      run(std::string(AQUANAV_BENCH_BIN) + " --scenes " + quote((dir_ / "scenes").string()) +
              " --planners bitrrt,rrtconnect --runs 2 --time-limit 0.5 --log-dir " +
              quote(logs.string()) + " 2>" + quote((dir_ / "bench.err").string()),
          &status);
  ASSERT_EQ(status, 0) << table;
  ASSERT_TRUE(fs::exists(logs / "two_walls.log"));
  ASSERT_TRUE(fs::exists(logs / "pillars.log"));
  EXPECT_NE(table.find("scene two_walls"), std::string::npos) << table;
  EXPECT_NE(table.find("scene pillars"), std::string::npos) << table;
  EXPECT_NE(table.find("bitrrt"), std::string::npos);
  EXPECT_NE(table.find("rrtconnect"), std::string::npos);

  const fs::path db = dir_ / "bench.db";
  run("ompl_benchmark_statistics " + quote((logs / "two_walls.log").string()) + " " +
          quote((logs / "pillars.log").string()) + " -d " + quote(db.string()) +
          " >/dev/null 2>&1",
      &status);
  ASSERT_EQ(status, 0);
  ASSERT_TRUE(fs::exists(db));

  // Summarise the database with Debian's Python (sqlite3 module), one fact per line.
  const std::string script =
      "import sqlite3,sys\n"
      "c=sqlite3.connect(sys.argv[1]).cursor()\n"
      "print('experiments', ','.join(sorted(r[0] for r in c.execute('SELECT name FROM experiments'))))\n"
      "print('planners', ','.join(sorted(set(r[0] for r in c.execute('SELECT name FROM plannerConfigs')))))\n"
      "cols=[r[1] for r in c.execute('PRAGMA table_info(runs)')]\n"
      "print('has_min_clearance', 'min_clearance' in cols)\n"
      "print('has_corrections', 'corrections' in cols)\n"
      "print('runs', c.execute('SELECT COUNT(*) FROM runs').fetchone()[0])\n"
      "print('solved', c.execute('SELECT SUM(solved) FROM runs').fetchone()[0])\n"
      "print('bad_clearance', c.execute('SELECT COUNT(*) FROM runs r JOIN experiments e ON "
      "r.experimentid=e.id WHERE r.solved=1 AND (r.min_clearance IS NULL OR r.min_clearance < "
      "0.49)').fetchone()[0])\n"
      "print('times_in_limit', c.execute('SELECT COUNT(*) FROM runs WHERE time > 0 AND time <= "
      "1.0').fetchone()[0])\n";
  {
    std::ofstream(dir_ / "check.py") << script;
  }
  const std::string facts =
      run("/usr/bin/python3 " + quote((dir_ / "check.py").string()) + " " + quote(db.string()),
          &status);
  ASSERT_EQ(status, 0) << facts;
  EXPECT_NE(facts.find("experiments pillars,two_walls\n"), std::string::npos) << facts;
  EXPECT_NE(facts.find("planners geometric_bitrrt,geometric_rrtconnect\n"), std::string::npos)
      << facts;
  EXPECT_NE(facts.find("has_min_clearance True\n"), std::string::npos) << facts;
  EXPECT_NE(facts.find("has_corrections True\n"), std::string::npos) << facts;
  // 2 scenes x 2 planners x 2 runs, all solved by these first-solution planners, with the
  // required clearance (d_min 0.6 and 0.5 minus the 0.01 m tolerance) and planning times.
  EXPECT_NE(facts.find("runs 8\n"), std::string::npos) << facts;
  EXPECT_NE(facts.find("solved 8\n"), std::string::npos) << facts;
  EXPECT_NE(facts.find("bad_clearance 0\n"), std::string::npos) << facts;
  EXPECT_NE(facts.find("times_in_limit 8\n"), std::string::npos) << facts;
}

TEST_F(BenchLog, BadOptionsExitTwo) {
  int status = 0;
  run(std::string(AQUANAV_BENCH_BIN) + " --planners nosuch --scenes " +
          quote((dir_ / "scenes").string()) + " >/dev/null 2>&1",
      &status);
  EXPECT_EQ(status, 2);
  run(std::string(AQUANAV_BENCH_BIN) + " --runs zero >/dev/null 2>&1", &status);
  EXPECT_EQ(status, 2);
  run(std::string(AQUANAV_BENCH_BIN) + " --scenes " + quote((dir_ / "nosuch").string()) +
          " >/dev/null 2>&1",
      &status);
  EXPECT_EQ(status, 2);
}

}  // namespace
