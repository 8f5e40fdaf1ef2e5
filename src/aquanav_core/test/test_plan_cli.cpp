// End-to-end tests of the built aquanav_plan (docs/cli.md, scripts/plan): JSON lines on stdout
// only, every required field, --out path YAML, --seed, --param and scene overrides, cloud
// obstacles, exit statuses 0 / 1 / 2 with a one-line cause on stderr.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

#ifndef AQUANAV_PLAN_BIN
#error "AQUANAV_PLAN_BIN (path of the built aquanav_plan) must be defined by CMake"
#endif
#ifndef AQUANAV_CAMPAIGN_BIN
#error "AQUANAV_CAMPAIGN_BIN (path of the built aquanav_campaign) must be defined by CMake"
#endif
#ifndef AQUANAV_MAP_BENCH_BIN
#error "AQUANAV_MAP_BENCH_BIN (path of the built aquanav_map_bench) must be defined by CMake"
#endif

struct CliRun {
  int status = -1;
  std::vector<std::string> stdout_lines;
  std::string stderr_text;
};

class PlanCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("aquanav_test_plan_cli_" + std::to_string(static_cast<long>(getpid())));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string data(const std::string& name) {
    return (fs::path(AQUANAV_SOURCE_DIR) / "test" / "data" / "ompl" / name).string();
  }

  CliRun plan(const std::string& args) const { return run(AQUANAV_PLAN_BIN, args); }

  CliRun run(const std::string& binary, const std::string& args) const {
    const fs::path err = dir_ / "stderr.txt";
    const std::string command = binary + " " + args + " 2>'" + err.string() + "'";
    CliRun r;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    std::string out;
    std::array<char, 4096> buf;
    size_t n = 0;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
    const int rc = pclose(pipe);
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    std::istringstream lines(out);
    for (std::string line; std::getline(lines, line);) r.stdout_lines.push_back(line);
    std::ifstream e(err);
    r.stderr_text.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
    return r;
  }

  std::string writeScene(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  fs::path dir_;
};

const std::vector<std::string> kRequiredFields = {
    "scene", "planner", "run", "success", "time_ms", "path_length_m", "min_clearance_m",
    "d_min_m", "waypoints", "corrections", "reason"};

TEST_F(PlanCli, JsonLinesAndPathYaml) {
  const fs::path out = dir_ / "path.yaml";
  const CliRun r = plan(data("two_walls.yaml") + " --planner rrtconnect --runs 2 --seed 3 --out '" +
                     out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.stderr_text;
  ASSERT_EQ(r.stdout_lines.size(), 2u) << "stdout must hold one JSON object per run only";
  nlohmann::json last;
  for (int i = 0; i < 2; ++i) {
    const auto j = nlohmann::json::parse(r.stdout_lines[i]);  // throws -> test error
    for (const auto& f : kRequiredFields) EXPECT_TRUE(j.contains(f)) << f;
    EXPECT_EQ(j["scene"], "two_walls");
    EXPECT_EQ(j["planner"], "rrtconnect");
    EXPECT_EQ(j["run"], i);
    EXPECT_EQ(j["success"], true);
    EXPECT_EQ(j["reason"], "");
    EXPECT_DOUBLE_EQ(j["d_min_m"].get<double>(), 0.6);
    EXPECT_GE(j["min_clearance_m"].get<double>(), 0.59);
    EXPECT_GT(j["path_length_m"].get<double>(), 10.0);  // walls force a detour
    EXPECT_GT(j["time_ms"].get<double>(), 0.0);
    EXPECT_EQ(j["corrections"], 0);
    last = j;
  }

  const YAML::Node y = YAML::LoadFile(out.string());
  EXPECT_EQ(y["scene"].as<std::string>(), "two_walls");
  EXPECT_EQ(y["planner"].as<std::string>(), "rrtconnect");
  EXPECT_EQ(y["frame"].as<std::string>(), "map");
  const YAML::Node wps = y["waypoints"];
  ASSERT_EQ(wps.size(), last["waypoints"].get<size_t>());
  double length_m = 0.0;
  for (size_t i = 0; i < wps.size(); ++i) {
    const auto p = wps[i]["position"].as<std::vector<double>>();
    const auto q = wps[i]["orientation_xyzw"].as<std::vector<double>>();
    ASSERT_EQ(p.size(), 3u);
    ASSERT_EQ(q.size(), 4u);
    EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-8);
    if (i > 0) {
      const auto p0 = wps[i - 1]["position"].as<std::vector<double>>();
      length_m += std::hypot(p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]);
    }
  }
  EXPECT_NEAR(length_m, last["path_length_m"].get<double>(), 1e-6);
  EXPECT_EQ(wps[0]["position"].as<std::vector<double>>(), (std::vector<double>{0, 0, -2}));
  EXPECT_EQ(wps[wps.size() - 1]["position"].as<std::vector<double>>(),
            (std::vector<double>{10, 0, -2}));
}

TEST_F(PlanCli, SameSeedSameResultAndParamOverrides) {
  const CliRun a = plan(data("two_walls.yaml") + " --planner rrtconnect --seed 5");
  const CliRun b = plan(data("two_walls.yaml") + " --planner rrtconnect --seed 5");
  ASSERT_EQ(a.status, 0);
  ASSERT_EQ(b.status, 0);
  const auto ja = nlohmann::json::parse(a.stdout_lines.at(0));
  const auto jb = nlohmann::json::parse(b.stdout_lines.at(0));
  EXPECT_EQ(ja["path_length_m"], jb["path_length_m"]);
  EXPECT_EQ(ja["waypoints"], jb["waypoints"]);

  // --param wins over the default; the scene's planner: block sets d_min 0.5 in pillars.
  const CliRun c = plan(data("two_walls.yaml") + " --planner rrtconnect --param d_min=0.8");
  ASSERT_EQ(c.status, 0) << c.stderr_text;
  const auto jc = nlohmann::json::parse(c.stdout_lines.at(0));
  EXPECT_DOUBLE_EQ(jc["d_min_m"].get<double>(), 0.8);
  EXPECT_GE(jc["min_clearance_m"].get<double>(), 0.79);
  const CliRun d = plan(data("pillars.yaml") + " --planner bitrrt");
  ASSERT_EQ(d.status, 0) << d.stderr_text;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(d.stdout_lines.at(0))["d_min_m"].get<double>(), 0.5);
}

TEST_F(PlanCli, CloudObstacleIsAvoided) {
  const CliRun r = plan(data("cloud_wall.yaml") + " --planner rrtconnect");
  ASSERT_EQ(r.status, 0) << r.stderr_text;
  const auto j = nlohmann::json::parse(r.stdout_lines.at(0));
  EXPECT_EQ(j["success"], true);
  // The straight line is 10 m and crosses the point wall: going round it is longer.
  EXPECT_GT(j["path_length_m"].get<double>(), 10.5);
}

TEST_F(PlanCli, VerboseRoutesTheCoreDebugMessagesToStderrOnly) {
  // The core's log hook (common/log.h): --verbose lowers it to debug, which includes OMPL's
  // messages; stdout keeps one JSON line per run either way.
  const std::string args = data("cloud_wall.yaml") + " --planner rrtconnect";
  const CliRun quiet = plan(args);
  const CliRun verbose = plan(args + " --verbose");
  ASSERT_EQ(quiet.status, 0) << quiet.stderr_text;
  ASSERT_EQ(verbose.status, 0) << verbose.stderr_text;
  EXPECT_EQ(quiet.stderr_text.find("[aquanav ompl debug]"), std::string::npos) << quiet.stderr_text;
  EXPECT_NE(verbose.stderr_text.find("[aquanav ompl debug]"), std::string::npos)
      << verbose.stderr_text;
  ASSERT_EQ(verbose.stdout_lines.size(), 1u);
  EXPECT_NO_THROW(nlohmann::json::parse(verbose.stdout_lines.at(0)));
}

TEST_F(PlanCli, NoPathExitsOne) {
  const std::string scene = writeScene("blocked.yaml", R"(name: blocked
bounds: {min: [-1, -3, -4], max: [9, 3, 0]}
start: {position: [0, 0, -2], rpy_deg: [0, 0, 0]}
goal: {position: [8, 0, -2]}
obstacles:
  - {name: full_wall, type: box, size: [0.4, 7.0, 5.0], position: [4, 0, -2]}
)");
  const CliRun r = plan(scene + " --planner rrtconnect --time-limit 0.2");
  EXPECT_EQ(r.status, 1) << r.stderr_text;
  ASSERT_EQ(r.stdout_lines.size(), 1u);
  const auto j = nlohmann::json::parse(r.stdout_lines[0]);
  EXPECT_EQ(j["success"], false);
  EXPECT_NE(j["reason"], "");
  EXPECT_TRUE(j["min_clearance_m"].is_null());  // no path, no clearance
  EXPECT_EQ(j["waypoints"], 0);
}

TEST_F(PlanCli, BadInputExitsTwoWithOneLineCause) {
  const std::string scene = data("two_walls.yaml");
  const std::string in_wall = writeScene("start_in_wall.yaml", R"(name: start_in_wall
bounds: {min: [-1, -3, -4], max: [9, 3, 0]}
start: {position: [4, 0, -2], rpy_deg: [0, 0, 0]}
goal: {position: [8, 0, -2]}
obstacles:
  - {name: wall, type: box, size: [0.4, 2.0, 2.0], position: [4, 0, -2]}
)");
  struct Case {
    std::string args;
    std::string expected_in_message;
  };
  const std::vector<Case> cases = {
      {scene + " --bogus", "--bogus"},
      {scene + " --runs two", "--runs"},
      {scene + " --time-limit -1", "--time-limit"},
      {scene + " --planner rrt_sharp", "rrt_sharp"},
      {scene + " --param no_such_param=1", "no_such_param"},
      {scene + " --param d_min=abc", "d_min"},
      {scene + " --param correction_check_step_ratio=3", "correction_check_step_ratio"},
      {(dir_ / "missing.yaml").string(), "missing.yaml"},
      {in_wall, "start_in_wall.yaml"},
      {"", "SCENE"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const CliRun r = plan(c.args);
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(r.stdout_lines.empty());
    EXPECT_NE(r.stderr_text.find(c.expected_in_message), std::string::npos) << r.stderr_text;
    // one line (possibly preceded by warnings)
    ASSERT_FALSE(r.stderr_text.empty());
    EXPECT_EQ(r.stderr_text.back(), '\n');
  }
  const CliRun help = plan("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_FALSE(help.stdout_lines.empty());
}

TEST_F(PlanCli, MapBenchBadOptionsExitTwoNamingTheOption) {
  // aquanav_map_bench rejects bad options before any work: exit 2, first stderr line names them.
  const std::vector<std::string> cases = {"--bogus",           "--threads 0",
                                          "--only nope",       "--covered-deferral -1",
                                          "--covered-deferral x", "--covered-tolerance 3",
                                          "--covered-tolerance", "--samples -2",
                                          "--param novalue", "--param bogus_m=1",
                                          "--param whole_hull_tolerance_m=-1",
                                          "--param free_space_thread=maybe"};
  for (const std::string& args : cases) {
    SCOPED_TRACE(args);
    const CliRun r = run(AQUANAV_MAP_BENCH_BIN, args);
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(r.stdout_lines.empty());
    const std::string first_line = r.stderr_text.substr(0, r.stderr_text.find('\n'));
    EXPECT_EQ(first_line.rfind("aquanav_map_bench: ", 0), 0u) << r.stderr_text;
    const std::string option = args.substr(0, args.find(' '));
    EXPECT_NE(first_line.find(option), std::string::npos) << r.stderr_text;
  }
}

TEST_F(PlanCli, CampaignBadInputExitsTwoAndFirstRunReproducesARunByItsIndex) {
  const std::string scene =
      (fs::path(AQUANAV_SOURCE_DIR).parent_path().parent_path() / "scenes" / "pool_a.yaml")
          .string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"'" + scene + "' --first-run -1", "--first-run"},
      {"'" + scene + "' --first-run x", "--first-run"},
      {"'" + scene + "' --runs 0", "--runs"},
      {"'" + scene + "' --param bogus=1", "bogus"},
      {"/nonexistent/scene.yaml", "/nonexistent/scene.yaml"}};
  for (const auto& [args, expected] : cases) {
    SCOPED_TRACE(args);
    const CliRun r = run(AQUANAV_CAMPAIGN_BIN, args);
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(r.stdout_lines.empty());
    const std::string first_line = r.stderr_text.substr(0, r.stderr_text.find('\n'));
    EXPECT_NE(first_line.find(expected), std::string::npos) << r.stderr_text;
  }
  // Run 3 of a batch alone (known map, a fraction of a second): its line says run 3 and carries
  // the true clearance of the path it was given.
  const fs::path runs = dir_ / "runs.jsonl";
  const CliRun r = run(AQUANAV_CAMPAIGN_BIN, "'" + scene + "' --mode known --runs 1 --first-run 3"
                                             " --jobs 1 --runs-out '" + runs.string() + "'");
  ASSERT_EQ(r.status, 0) << r.stderr_text;
  std::ifstream in(runs);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["run"].get<int>(), 3);
  ASSERT_TRUE(j["min_path_clearance_m"].is_number());
  // The body swims that path: its own clearance is the path's less the tracking error.
  EXPECT_GE(j["min_path_clearance_m"].get<double>(), 0.6 - 0.02);
  EXPECT_LE(j["min_clearance_m"].get<double>(), j["min_path_clearance_m"].get<double>() + 0.2);
  EXPECT_FALSE(std::getline(in, line)) << "one run only";
}

TEST_F(PlanCli, SimBadOptionsExitTwoNamingTheOptionBeforeStartingRos) {
  // scripts/sim's runner (docs/cli.md, scripts/sim) checks its options before any roscore:
  // exit 2, one line naming the option. Run with the system Python, as scripts/sim does.
  const fs::path runner =
      fs::path(AQUANAV_SOURCE_DIR).parent_path() / "aquanav_tools" / "scripts" / "sim_runner";
  ASSERT_TRUE(fs::exists(runner)) << runner;
  const std::string scene =
      (fs::path(AQUANAV_SOURCE_DIR).parent_path().parent_path() / "scenes" / "pool_a.yaml")
          .string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--launch-arg bogus", "--launch-arg"},
      {"--launch-arg scene:=/tmp/other.yaml", "scene is set by scripts/sim"},
      {"--launch-arg 1x:=2", "--launch-arg"},
      {"--launch-arg map_known_floor_scene:=", "empty value"},
      {"--param d_min", "--param"},
      {"--rate 0", "--rate"}};
  for (const auto& [args, expected] : cases) {
    SCOPED_TRACE(args);
    const CliRun r = run("/usr/bin/python3 '" + runner.string() + "'", "'" + scene + "' " + args);
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(r.stdout_lines.empty());
    const std::string first_line = r.stderr_text.substr(0, r.stderr_text.find('\n'));
    EXPECT_NE(first_line.find(expected), std::string::npos) << r.stderr_text;
    EXPECT_EQ(r.stderr_text.find("roslaunch on port"), std::string::npos) << "ROS was started";
  }
}

}  // namespace
