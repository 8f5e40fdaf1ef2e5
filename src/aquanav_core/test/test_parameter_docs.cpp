// Parameters must not drift between code, README and dynamic_reconfigure (STYLE.md pitfalls:
// mpc_local_planner #24, navigation2 #2592). PlannerConfig's table is the single source of truth;
// this test fails when the README's table or PlannerReconfigure.cfg disagree with it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "aquanav_core/planning/planner_config.h"

namespace aquanav {
namespace {

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kRepo = std::string(AQUANAV_SOURCE_DIR) + "/../..";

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

TEST(ParameterDocs, ReadmeTableListsEveryParameterWithItsDefault) {
  const std::string readme = readFile(kRepo + "/README.md");
  for (const ParamInfo& p : plannerParamInfo()) {
    const std::regex row("\\| `" + p.name + "` \\| " + p.type + " \\| ([^|]+) \\|");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(readme, m, row))
        << "README.md has no parameter row for '" << p.name << "' (regenerate with scripts/param_table)";
    std::string value = m[1].str();
    value.erase(value.find_last_not_of(' ') + 1);
    EXPECT_TRUE(sameValue(value, p.default_value))
        << p.name << ": README says " << value << ", PlannerConfig says " << p.default_value;
  }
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

}  // namespace
}  // namespace aquanav
