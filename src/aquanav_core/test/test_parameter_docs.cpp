// Documents must not drift from the code (parameters drifting between code, YAML, .cfg and docs
// is a known pitfall: mpc_local_planner #24, navigation2 #2592). PlannerConfig's table and the
// Config structs are the single source of truth; these tests fail when docs/parameters.md (generated
// by scripts/param_table), PlannerReconfigure.cfg, the CLI contract in docs/cli.md or the ROS API
// in README.md disagree with the code.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "aquanav_core/mapping/online_map.h"
#include "aquanav_core/navigation/online_navigator.h"
#include "aquanav_core/planning/mover_tracker.h"
#include "aquanav_core/planning/planner_config.h"

namespace aquanav {
namespace {

namespace fs = std::filesystem;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kRepo = std::string(AQUANAV_SOURCE_DIR) + "/../..";

/// Runs a shell command; returns its exit status and stdout.
int runCommand(const std::string& command, std::string* out) {
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) out->append(buffer.data(), n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// The text of docs/cli.md's section about `scripts/NAME` (up to the next "## " heading).
std::string cliSection(const std::string& name) {
  const std::string cli = readFile(kRepo + "/docs/cli.md");
  const std::string heading = "## `scripts/" + name + "`";
  const size_t begin = cli.find(heading);
  if (begin == std::string::npos) return "";
  const size_t end = cli.find("\n## ", begin + heading.size());
  return cli.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

bool sameValue(const std::string& a, const std::string& b) {
  if (a == b) return true;
  auto lower = [](std::string s) {
    for (auto& c : s) c = static_cast<char>(std::tolower(c));
    return s;
  };
  if (lower(a) == lower(b)) return true;  // True/true
  try {
    return std::abs(std::stod(a) - std::stod(b)) <= 1e-12 * std::max(1.0, std::abs(std::stod(a)));
  } catch (const std::exception&) {
    return false;
  }
}

/// The text of docs/parameters.md's section whose heading starts with `heading` (up to the next
/// "## " heading).
std::string docSection(const std::string& doc, const std::string& heading) {
  const size_t begin = doc.find("\n## " + heading);
  if (begin == std::string::npos) return "";
  const size_t end = doc.find("\n## ", begin + 4);
  return doc.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

/// Every parameter of a core parameter table has its row in `section` of docs/parameters.md,
/// with the code's type, default, unit and allowed range.
void expectDocumented(const std::string& section, const std::vector<ParamInfo>& params,
                      const std::string& table) {
  ASSERT_FALSE(section.empty()) << "docs/parameters.md has no section for the " << table
                                << " table (scripts/param_table --write)";
  ASSERT_FALSE(params.empty()) << table;
  for (const ParamInfo& p : params) {
    const std::regex row("\\| `" + p.name + "` \\| " + p.type +
                         " \\| ([^|]+) \\| ([^|]+) \\| ([^|]+) \\|");
    std::smatch m;
    if (!std::regex_search(section, m, row)) {
      ADD_FAILURE() << "docs/parameters.md's " << table << " table has no row for '" << p.name
                    << "' of type " << p.type << " (scripts/param_table --write)";
      continue;
    }
    auto cell = [&](int k) {
      std::string v = m[k].str();
      v.erase(v.find_last_not_of(' ') + 1);
      return v;
    };
    EXPECT_TRUE(sameValue(cell(1), p.default_value))
        << table << " " << p.name << ": docs/parameters.md says " << cell(1) << ", the code says "
        << p.default_value;
    EXPECT_EQ(cell(2), p.unit.empty() ? "-" : p.unit) << table << " " << p.name << ": unit";
    EXPECT_EQ(cell(3), p.range.empty() ? "any" : p.range) << table << " " << p.name
                                                           << ": allowed values";
  }
}

/// Values a range text ("> 0", ">= 2", "< 1", "<= 1", "in [0, 2]", "in (0, 5]", "0, 4 or 8")
/// excludes: just beyond each bound (or above the largest value of a set).
std::vector<std::string> excludedValues(const std::string& range) {
  std::vector<std::string> out;
  std::smatch m;
  auto num = [](const std::string& s) { return std::stod(s); };
  auto text = [](double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  };
  if (std::regex_match(range, m, std::regex("> (\\S+)"))) {
    out.push_back(m[1].str());
  } else if (std::regex_match(range, m, std::regex(">= (\\S+)"))) {
    out.push_back(text(num(m[1].str()) - 1.0));
  } else if (std::regex_match(range, m, std::regex("< (\\S+)"))) {
    out.push_back(m[1].str());
  } else if (std::regex_match(range, m, std::regex("<= (\\S+)"))) {
    out.push_back(text(num(m[1].str()) + 1.0));
  } else if (std::regex_match(range, m, std::regex("in ([\\[(])(\\S+), (\\S+)([\\])])"))) {
    out.push_back(m[1].str() == "(" ? m[2].str() : text(num(m[2].str()) - 1.0));
    out.push_back(m[4].str() == ")" ? m[3].str() : text(num(m[3].str()) + 1.0));
  } else if (!range.empty()) {
    double largest = -std::numeric_limits<double>::infinity();
    const std::regex value("-?[0-9.]+(?:e[-+]?[0-9]+)?");
    for (auto it = std::sregex_iterator(range.begin(), range.end(), value);
         it != std::sregex_iterator(); ++it) {
      largest = std::max(largest, num(it->str()));
    }
    EXPECT_TRUE(std::isfinite(largest)) << "range text not understood: " << range;
    if (std::isfinite(largest)) out.push_back(text(largest + 1.0));
  }
  return out;
}

/// Each documented range is the check the setter applies: a value just outside it is refused
/// with an error naming the parameter, and the default is accepted.
template <typename Config, typename Set>
void expectRangesChecked(const std::vector<ParamInfo>& params, Set set, const std::string& table) {
  int checked = 0;
  for (const ParamInfo& p : params) {
    Config c;
    EXPECT_NO_THROW(set(c, p.name, p.default_value)) << table << " " << p.name << " default";
    for (const std::string& value : excludedValues(p.range)) {
      Config d;
      try {
        set(d, p.name, value);
        ADD_FAILURE() << table << " " << p.name << " = " << value << " accepted, documented range "
                      << p.range;
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("parameter '" + p.name + "'"), std::string::npos)
            << e.what();
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 3) << table << ": no range checked";
}

TEST(ParameterDocs, ParametersDocListsEveryPlannerParameterWithItsDefault) {
  const std::string doc = readFile(kRepo + "/docs/parameters.md");
  expectDocumented(docSection(doc, "Planner ("), plannerParamInfo(), "planner");
}

TEST(ParameterDocs, ParametersDocListsEveryNavigatorMoverAndMapParameterWithItsRange) {
  // A default, unit or range changed in the online navigator's, the mover tracker's or the
  // online map's table without regenerating docs/parameters.md fails here, row by row.
  const std::string doc = readFile(kRepo + "/docs/parameters.md");
  expectDocumented(docSection(doc, "Online navigator ("), onlineNavigatorParamInfo(),
                   "online navigator");
  expectDocumented(docSection(doc, "Mover tracker ("), moverTrackerParamInfo(), "mover tracker");
  expectDocumented(docSection(doc, "Online map ("), onlineMapParamInfo(), "online map");
}

TEST(ParameterDocs, EveryTableRejectsWhatItsRangeExcludes) {
  expectRangesChecked<PlannerConfig>(plannerParamInfo(), setPlannerParam, "planner");
  expectRangesChecked<OnlineNavigatorConfig>(onlineNavigatorParamInfo(), setOnlineNavigatorParam,
                                             "online navigator");
  expectRangesChecked<MoverTrackerConfig>(moverTrackerParamInfo(), setMoverTrackerParam,
                                          "mover tracker");
  expectRangesChecked<OnlineMapConfig>(onlineMapParamInfo(), setOnlineMapParam, "online map");
}

TEST(ParameterDocs, TableSettersCommitOnlyValidValues) {
  MoverTrackerConfig movers;
  setMoverTrackerParam(movers, "mover_horizon_s", "2");
  EXPECT_EQ(movers.horizon_s, 2.0);
  EXPECT_THROW(setMoverTrackerParam(movers, "mover_horizon_s", "-1"), std::invalid_argument);
  EXPECT_EQ(getMoverTrackerParam(movers, "mover_horizon_s"), "2");
  EXPECT_THROW(setMoverTrackerParam(movers, "horizon_s", "1"), std::invalid_argument);
  // One map name sets every field that must agree.
  OnlineMapConfig map;
  setOnlineMapParam(map, "resolution_m", "0.05");
  EXPECT_EQ(map.history.resolution_m, 0.05);
  EXPECT_EQ(map.hulls.resolution_m, 0.05);
  setOnlineMapParam(map, "max_range_m", "4");
  EXPECT_EQ(map.history.max_range_m, 4.0);
  EXPECT_EQ(map.free.max_range_m, 4.0);
  try {
    setOnlineMapParam(map, "rebuild_threads", "0");
    ADD_FAILURE() << "rebuild_threads 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "parameter 'rebuild_threads': must be in [1, 64]");
  }
  EXPECT_EQ(getOnlineMapParam(map, "rebuild_threads"),
            getOnlineMapParam(OnlineMapConfig(), "rebuild_threads"));
}

TEST(ParameterDocs, PlannerRangesRejectWhatTheyExclude) {
  // The range printed in the table is the check setPlannerParam applies.
  PlannerConfig c;
  EXPECT_THROW(setPlannerParam(c, "d_min", "0"), std::invalid_argument);
  EXPECT_NO_THROW(setPlannerParam(c, "d_min", "0.01"));
  EXPECT_THROW(setPlannerParam(c, "correction_check_step_ratio", "2.5"), std::invalid_argument);
  EXPECT_NO_THROW(setPlannerParam(c, "correction_check_step_ratio", "2"));
  try {
    setPlannerParam(c, "init_bulge_directions", "3");
    ADD_FAILURE() << "init_bulge_directions 3 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "parameter 'init_bulge_directions': must be 0, 4 or 8");
  }
  for (const ParamInfo& p : plannerParamInfo()) {
    if (p.name == "d_min") {
      EXPECT_EQ(p.range, "> 0");
    }
    if (p.name == "min_waypoints") {
      EXPECT_EQ(p.range, ">= 2");
    }
    if (p.name == "correction_check_step_ratio") {
      EXPECT_EQ(p.range, "in [0, 2]");
    }
    if (p.name == "length_coeff") {
      EXPECT_EQ(p.range, "");
    }
  }
}

TEST(ParameterDocs, DynamicReconfigureRangesLieInsideThePlannerRanges) {
  // A slider end that setPlannerParam rejects would be a value the GUI offers but the planner
  // refuses.
  const std::string cfg = readFile(kRepo + "/src/aquanav_ros/cfg/PlannerReconfigure.cfg");
  const std::regex add(
      "gen\\.add\\(\"([a-z_0-9]+)\",\\s*(double_t|int_t),\\s*\\d+,\\s*\"[^\"]*\",\\s*[^,]+,\\s*([^,]+),\\s*([^,\\)]+)\\)");
  int checked = 0;
  for (auto it = std::sregex_iterator(cfg.begin(), cfg.end(), add); it != std::sregex_iterator();
       ++it, ++checked) {
    const std::string name = (*it)[1].str();
    for (int k = 3; k <= 4; ++k) {
      std::string bound = (*it)[k].str();
      bound.erase(0, bound.find_first_not_of(' '));
      bound.erase(bound.find_last_not_of(' ') + 1);
      PlannerConfig c;
      EXPECT_NO_THROW(setPlannerParam(c, name, bound))
          << "PlannerReconfigure.cfg: " << name << " slider bound " << bound;
    }
  }
  EXPECT_GE(checked, 5) << "no numeric gen.add(...) with min and max parsed";
}

TEST(ParameterDocs, ParametersDocIsTheGeneratorsOutput) {
  // Covers every table (controller, map, replanner, mover tracker, sim): the generator reads the
  // Config structs and the ROS parameter loaders, so a changed default, doc or name shows here.
  std::string out;
  const std::string command = "/usr/bin/python3 '" + kRepo +
                              "/src/aquanav_tools/scripts/param_doc' --plan-bin '" +
                              AQUANAV_PLAN_BIN + "' --check 2>&1";
  EXPECT_EQ(runCommand(command, &out), 0)
      << out << "regenerate with scripts/param_table --write and commit docs/parameters.md";
}

TEST(ParameterDocs, DynamicReconfigureUsesPlannerConfigNamesAndDefaults) {
  const std::string cfg = readFile(kRepo + "/src/aquanav_ros/cfg/PlannerReconfigure.cfg");
  const std::regex add("gen\\.add\\(\"([a-z_0-9]+)\",\\s*\\w+,\\s*\\d+,\\s*\"[^\"]*\",\\s*([^,\\)]+)");
  int checked = 0;
  for (auto it = std::sregex_iterator(cfg.begin(), cfg.end(), add); it != std::sregex_iterator();
       ++it) {
    const std::string name = (*it)[1].str();
    std::string value = (*it)[2].str();
    value.erase(0, value.find_first_not_of(' '));
    std::string expected;
    try {
      expected = getPlannerParam(PlannerConfig{}, name);
    } catch (const std::invalid_argument& e) {
      ADD_FAILURE() << "PlannerReconfigure.cfg: " << e.what();
      continue;
    }
    EXPECT_TRUE(sameValue(value, expected))
        << "PlannerReconfigure.cfg default of " << name << " is " << value << ", PlannerConfig's is "
        << expected;
    ++checked;
  }
  EXPECT_GE(checked, 5) << "no gen.add(...) entries parsed from PlannerReconfigure.cfg";
}

TEST(CliDocs, EveryJsonFieldOfPlanIsDocumented) {
  std::string out;
  const std::string command = std::string("'") + AQUANAV_PLAN_BIN + "' '" + AQUANAV_SCENES_DIR +
                              "/pool_a.yaml' --planner trajopt 2>/dev/null";
  runCommand(command, &out);
  const std::string section = cliSection("plan");
  ASSERT_FALSE(section.empty()) << "docs/cli.md has no section ## `scripts/plan`";
  const std::regex key("\"([a-z_0-9]+)\":");
  int fields = 0;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), key); it != std::sregex_iterator();
       ++it, ++fields) {
    const std::string name = (*it)[1].str();
    EXPECT_NE(section.find("| `" + name + "` |"), std::string::npos)
        << "scripts/plan prints the JSON field '" << name << "', docs/cli.md does not document it";
  }
  EXPECT_GE(fields, 11) << "no JSON fields parsed from: " << out;
}

TEST(CliDocs, EveryJsonFieldOfSimIsDocumented) {
  // scripts/sim's JSON line is built by the run monitor (its result dict) and the runner.
  const std::string section = cliSection("sim");
  ASSERT_FALSE(section.empty()) << "docs/cli.md has no section ## `scripts/sim`";
  const std::string tools = kRepo + "/src/aquanav_tools";
  const std::string monitor = readFile(tools + "/src/aquanav_tools/monitor.py");
  const std::string runner = readFile(tools + "/scripts/sim_runner");
  std::set<std::string> fields;
  const std::regex entry("\\n\\s+\"([a-z_0-9]+)\":");           // a dict entry on its own line
  const std::regex key("[{,] ?\"([a-z_0-9]+)\":|result\\[\"([a-z_0-9]+)\"\\]");  // {"k": , "k": result["k"]
  for (auto it = std::sregex_iterator(monitor.begin(), monitor.end(), entry);
       it != std::sregex_iterator(); ++it) {
    fields.insert((*it)[1].str());
  }
  for (auto it = std::sregex_iterator(runner.begin(), runner.end(), key);
       it != std::sregex_iterator(); ++it) {
    fields.insert((*it)[1].matched ? (*it)[1].str() : (*it)[2].str());
  }
  EXPECT_GE(fields.size(), 11u) << "no JSON fields parsed from monitor.py / sim_runner";
  for (const std::string& name : fields) {
    EXPECT_NE(section.find("`" + name + "`"), std::string::npos)
        << "scripts/sim prints the JSON field '" << name << "', docs/cli.md does not document it";
  }
}

TEST(CliDocs, EveryOptionOfPlanBenchAndCampaignIsDocumented) {
  for (const std::string tool : {"plan", "bench", "campaign"}) {
    std::string help;
    const std::string bin = tool == "plan" ? AQUANAV_PLAN_BIN
                                           : (fs::path(AQUANAV_PLAN_BIN).parent_path() /
                                              ("aquanav_" + tool)).string();
    if (!fs::exists(bin)) continue;  // built with the package; its own tests check it exists
    runCommand("'" + bin + "' --help 2>&1", &help);
    const std::string section = cliSection(tool);
    ASSERT_FALSE(section.empty()) << "docs/cli.md has no section ## `scripts/" << tool << "`";
    const std::regex option("(--[a-z][a-z-]+)");
    int options = 0;
    for (auto it = std::sregex_iterator(help.begin(), help.end(), option);
         it != std::sregex_iterator(); ++it, ++options) {
      const std::string name = (*it)[1].str();
      EXPECT_NE(section.find(name), std::string::npos)
          << tool << " --help lists " << name << ", docs/cli.md's scripts/" << tool
          << " section does not";
    }
    EXPECT_GE(options, 3) << tool << " --help: " << help;
  }
}

TEST(CliDocs, EveryJsonFieldOfCampaignIsDocumented) {
  // The per-scene JSON line of aquanav_campaign (behind scripts/campaign) is built field by
  // field in campaign_main.cpp as line["..."] = ...
  const std::string section = cliSection("campaign");
  ASSERT_FALSE(section.empty()) << "docs/cli.md has no section ## `scripts/campaign`";
  const fs::path source = fs::path(AQUANAV_SOURCE_DIR) / "apps" / "campaign_main.cpp";
  if (!fs::exists(source)) GTEST_SKIP() << "no campaign tool in this tree";
  const std::string code = readFile(source.string());
  const std::regex key("\\bline\\[\"([a-z_0-9]+)\"\\]\\s*=[^=]");  // assignments, not reads
  int fields = 0;
  for (auto it = std::sregex_iterator(code.begin(), code.end(), key); it != std::sregex_iterator();
       ++it, ++fields) {
    const std::string name = (*it)[1].str();
    EXPECT_NE(section.find("`" + name + "`"), std::string::npos)
        << "scripts/campaign prints the JSON field '" << name << "', docs/cli.md does not document it";
  }
  EXPECT_GE(fields, 15) << "no line[\"...\"] fields parsed from campaign_main.cpp";
}

TEST(RosApiDocs, EveryParameterALaunchFileSetsIsADocumentedParameterOfItsNodelet) {
  // A misspelt <param> is silently ignored by the nodelet: each name a launch file gives a
  // nodelet must be in that nodelet's section of docs/parameters.md (or the tables it reads: the
  // planner, online navigator and mover tracker tables, the online map table).
  const std::string doc = readFile(kRepo + "/docs/parameters.md");
  auto section = [&](const std::string& heading) {
    const size_t begin = doc.find("\n## " + heading);
    if (begin == std::string::npos) return std::string();
    const size_t end = doc.find("\n## ", begin + 4);
    return doc.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
  };
  const std::string planner_table =
      section("Planner (") + section("Online navigator (") + section("Mover tracker (");
  const std::string map_table = section("Online map (");
  const std::string frames = section("Frames");
  const std::regex node("<node[^>]*args=\"load aquanav_ros/(\\w+)[^\"]*\"[^>]*>([\\s\\S]*?)</node>");
  const std::regex param("<param[^>]*name=\"(\\w+)\"");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(kRepo + "/launch")) {
    if (entry.path().extension() != ".launch") continue;
    const std::string text = readFile(entry.path().string());
    for (auto n = std::sregex_iterator(text.begin(), text.end(), node); n != std::sregex_iterator();
         ++n) {
      const std::string nodelet = (*n)[1].str(), body = (*n)[2].str();
      const std::string own = section(nodelet + " ");
      ASSERT_FALSE(own.empty()) << "docs/parameters.md has no section for " << nodelet;
      for (auto q = std::sregex_iterator(body.begin(), body.end(), param);
           q != std::sregex_iterator(); ++q, ++checked) {
        const std::string row = "| `" + (*q)[1].str() + "` |";
        const bool known = own.find(row) != std::string::npos ||
                           frames.find(row) != std::string::npos ||
                           (nodelet == "PlannerNodelet" && planner_table.find(row) != std::string::npos) ||
                           (nodelet == "MapNodelet" && map_table.find(row) != std::string::npos);
        EXPECT_TRUE(known) << entry.path().filename().string() << " sets '" << (*q)[1].str()
                           << "' on " << nodelet << ", which docs/parameters.md does not list for it";
      }
    }
  }
  EXPECT_GE(checked, 10) << "no <param> of an aquanav nodelet parsed from launch/";
}

TEST(RosApiDocs, ControllerReconfigureUsesTheControllersParametersAndDefaults) {
  // cfg/ControllerReconfigure.cfg against the controller's section of docs/parameters.md, which
  // is generated from WaypointControllerConfig (ParametersDocIsTheGeneratorsOutput).
  const std::string doc = readFile(kRepo + "/docs/parameters.md");
  const size_t begin = doc.find("\n## ControllerNodelet");
  ASSERT_NE(begin, std::string::npos) << "docs/parameters.md has no ControllerNodelet section";
  const std::string controller = doc.substr(begin, doc.find("\n## ", begin + 4) - begin);
  const std::string cfg = readFile(kRepo + "/src/aquanav_ros/cfg/ControllerReconfigure.cfg");
  const std::regex add("gen\\.add\\(\"([a-z_0-9]+)\",\\s*\\w+,\\s*\\d+,\\s*\"[^\"]*\",\\s*([^,\\)]+)");
  int checked = 0;
  for (auto it = std::sregex_iterator(cfg.begin(), cfg.end(), add); it != std::sregex_iterator();
       ++it, ++checked) {
    const std::string name = (*it)[1].str();
    std::string value = (*it)[2].str();
    value.erase(0, value.find_first_not_of(' '));
    const std::regex row("\\| `" + name + "` \\| \\w+ \\| ([^|]+) \\|");
    std::smatch m;
    if (!std::regex_search(controller, m, row)) {
      ADD_FAILURE() << "ControllerReconfigure.cfg: '" << name << "' is not a controller parameter";
      continue;
    }
    std::string documented = m[1].str();
    documented.erase(documented.find_last_not_of(' ') + 1);
    EXPECT_TRUE(sameValue(value, documented))
        << "ControllerReconfigure.cfg default of " << name << " is " << value
        << ", WaypointControllerConfig's is " << documented;
  }
  EXPECT_GE(checked, 5) << "no gen.add(...) entries parsed from ControllerReconfigure.cfg";
}

TEST(RosApiDocs, EveryTopicOfTheNodeletsIsInTheReadme) {
  const std::string readme = readFile(kRepo + "/README.md");
  const std::regex topic(
      "(?:advertise<[\\w:]+>|subscribe)\\(\\s*(?:ns \\+ )?\"([A-Za-z_/]+)\"");
  int topics = 0;
  for (const auto& entry : fs::directory_iterator(kRepo + "/src/aquanav_ros/src")) {
    if (entry.path().extension() != ".cpp") continue;
    const std::string code = readFile(entry.path().string());
    for (auto it = std::sregex_iterator(code.begin(), code.end(), topic);
         it != std::sregex_iterator(); ++it, ++topics) {
      const std::string name = (*it)[1].str();
      EXPECT_NE(readme.find("`" + name + "`"), std::string::npos)
          << entry.path().filename().string() << " uses the topic '" << name
          << "', README.md's ROS API does not list it";
    }
  }
  EXPECT_GE(topics, 10) << "no topics parsed from src/aquanav_ros/src";
}

TEST(RepositoryDocs, NoFilePointsOutsideTheRepository) {
  // The team's contracts live outside the repository; a clone has none of them, so no file
  // (recorded bags included: they embed message definitions) may name them. The names are
  // split here so that this file does not match itself.
  const std::vector<std::string> outside = {std::string("../") + "shared",
                                            std::string("INTERFACES") + ".md",
                                            std::string("STYLE") + ".md",
                                            std::string("ENVIRONMENT") + ".md",
                                            std::string("ARCHITECTURE") + ".md"};
  const std::set<std::string> skipped = {".git", "build", "devel", "logs", "install", ".deps"};
  namespace fs = std::filesystem;
  const fs::path root = fs::weakly_canonical(fs::path(kRepo));
  int files = 0;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    if (it->is_directory()) {
      if (it.depth() == 0 && skipped.count(it->path().filename().string())) {
        it.disable_recursion_pending();
      }
      continue;
    }
    if (!it->is_regular_file()) continue;
    ++files;
    const std::string text = readFile(it->path().string());
    for (const auto& name : outside) {
      EXPECT_EQ(text.find(name), std::string::npos)
          << fs::relative(it->path(), root).string() << " names " << name
          << ", which a clone of the repository does not have";
    }
  }
  EXPECT_GT(files, 100) << "the repository was not found at " << root;
}

}  // namespace
}  // namespace aquanav
