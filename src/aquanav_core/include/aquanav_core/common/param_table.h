/**
 * @file param_table.h
 * @brief The one parameter mechanism of the Config structs, after OMPL's declareParam: each
 * parameter is declared once, in a table, with its name, type, unit, meaning and allowed range,
 * and a setter and getter of its Config field. The table sets parameters from text (command
 * line, scene files, ROS parameters), range-checks them and documents them
 * (docs/parameters.md is generated from ParamInfo; test_parameter_docs compares the two).
 *
 * Used by PlannerConfig, OnlineNavigatorConfig, MoverTrackerConfig and OnlineMapConfig.
 */
#pragma once

#include <functional>
#include <stdexcept>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace aquanav {

/// Allowed values of a numeric parameter, in the parameter's documented unit. Default: any
/// finite value of its type.
struct ParamRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;      ///< lo itself excluded
  bool hi_open = false;      ///< hi itself excluded
  std::vector<double> only;  ///< a discrete set instead of an interval, if not empty

  bool contains(double v) const;
  /// "> 0", ">= 2", "<= 1", "in [0, 2]", "in (0, 5]", "0, 4 or 8"; "" for any value.
  std::string text() const;

  static ParamRange any() { return ParamRange(); }
  /// v > lo.
  static ParamRange above(double lo);
  /// v >= lo.
  static ParamRange atLeast(double lo);
  /// lo <= v <= hi.
  static ParamRange between(double lo, double hi);
  /// An interval with open or closed ends.
  static ParamRange interval(double lo, bool lo_open, double hi, bool hi_open);
  static ParamRange oneOf(std::vector<double> values);
};

/// One parameter as documented (docs/parameters.md, --help).
struct ParamInfo {
  std::string name;
  std::string type;           ///< "double", "int", "bool" or "string"
  std::string default_value;  ///< as text, in the parameter's unit
  std::string doc;            ///< meaning, without the unit
  std::string range;          ///< allowed values (ParamRange::text()); "" = any
  std::string unit;           ///< "m", "s", "deg", "m/s", ...; "" = none
};

/// Text of a double as the tables print it (6 significant digits).
std::string formatParamValue(double v);
/// Parse helpers: throw std::invalid_argument "parameter 'NAME': 'TEXT' is not ...".
double parseParamDouble(const std::string& name, const std::string& text);
int parseParamInt(const std::string& name, const std::string& text);
bool parseParamBool(const std::string& name, const std::string& text);

/**
 * The parameters of one Config struct. Declare them once, in order:
 *
 *   ParamTable<MyConfig> t("my component");
 *   t.real("gate_m", &MyConfig::gate_m, "m", "gate of ...", ParamRange::atLeast(0));
 *
 * A field of a nested struct is reached by an accessor, `[](auto& c) -> auto& { return
 * c.sub.field; }`; `scale` converts the documented unit to the stored one (deg -> rad:
 * M_PI / 180). set() checks the range in the documented unit and commits only a valid value.
 */
template <typename Config>
class ParamTable {
 public:
  struct Entry {
    std::string name;
    std::string type;
    std::string unit;
    std::string doc;
    ParamRange range;
    /// Numeric value in the documented unit (double, int; bool as 0/1).
    std::function<double(const Config&)> get_number;
    std::function<void(Config&, double)> set_number;
    /// Text value (string parameters only).
    std::function<std::string(const Config&)> get_text;
    std::function<void(Config&, const std::string&)> set_text;
  };

  /// kind names the table in errors: "unknown <kind> parameter 'x'".
  explicit ParamTable(std::string kind) : kind_(std::move(kind)) {}

  template <typename Access>
  ParamTable& real(const char* name, Access access, const char* unit, const char* doc,
                   ParamRange range = ParamRange::any(), double scale = 1.0) {
    Entry e = entry(name, "double", unit, doc, range);
    e.get_number = [access, scale](const Config& c) { return access(c) / scale; };
    e.set_number = [access, scale](Config& c, double v) { access(c) = v * scale; };
    entries_.push_back(std::move(e));
    return *this;
  }
  ParamTable& real(const char* name, double Config::*member, const char* unit, const char* doc,
                   ParamRange range = ParamRange::any(), double scale = 1.0) {
    return real(name, memberAccess(member), unit, doc, range, scale);
  }

  template <typename Access>
  ParamTable& integer(const char* name, Access access, const char* unit, const char* doc,
                      ParamRange range = ParamRange::any()) {
    Entry e = entry(name, "int", unit, doc, range);
    e.get_number = [access](const Config& c) { return static_cast<double>(access(c)); };
    e.set_number = [access](Config& c, double v) { access(c) = static_cast<int>(v); };
    entries_.push_back(std::move(e));
    return *this;
  }
  ParamTable& integer(const char* name, int Config::*member, const char* unit, const char* doc,
                      ParamRange range = ParamRange::any()) {
    return integer(name, memberAccess(member), unit, doc, range);
  }

  template <typename Access>
  ParamTable& boolean(const char* name, Access access, const char* doc) {
    Entry e = entry(name, "bool", "", doc, ParamRange::any());
    e.get_number = [access](const Config& c) { return access(c) ? 1.0 : 0.0; };
    e.set_number = [access](Config& c, double v) { access(c) = v != 0.0; };
    entries_.push_back(std::move(e));
    return *this;
  }
  ParamTable& boolean(const char* name, bool Config::*member, const char* doc) {
    return boolean(name, memberAccess(member), doc);
  }

  ParamTable& text(const char* name, std::string Config::*member, const char* doc) {
    Entry e = entry(name, "string", "", doc, ParamRange::any());
    e.get_text = [member](const Config& c) { return c.*member; };
    e.set_text = [member](Config& c, const std::string& t) { c.*member = t; };
    entries_.push_back(std::move(e));
    return *this;
  }

  /// A double parameter with its own conversion (e.g. a rate stored as a period).
  ParamTable& custom(const char* name, const char* unit, const char* doc, ParamRange range,
                     std::function<double(const Config&)> get,
                     std::function<void(Config&, double)> set) {
    Entry e = entry(name, "double", unit, doc, range);
    e.get_number = std::move(get);
    e.set_number = std::move(set);
    entries_.push_back(std::move(e));
    return *this;
  }

  const std::vector<Entry>& entries() const { return entries_; }

  bool has(const std::string& name) const { return findOrNull(name) != nullptr; }

  /// Sets one parameter from text; commits only a value that parses and lies in the range.
  /// @throws std::invalid_argument naming the parameter ("parameter 'x': must be > 0") or,
  /// for an unknown name, the table ("unknown <kind> parameter 'x'").
  void set(Config& config, const std::string& name, const std::string& value) const {
    const Entry& e = find(name);
    if (e.type == "string") {
      e.set_text(config, value);
      return;
    }
    double v = 0.0;
    if (e.type == "double") {
      v = parseParamDouble(name, value);
    } else if (e.type == "int") {
      v = parseParamInt(name, value);
    } else {
      v = parseParamBool(name, value) ? 1.0 : 0.0;
    }
    if (e.type != "bool" && !e.range.contains(v)) {
      throw std::invalid_argument("parameter '" + name + "': must be " + e.range.text());
    }
    Config candidate = config;
    e.set_number(candidate, v);
    config = candidate;
  }

  /// Current value as text. @throws std::invalid_argument for an unknown name.
  std::string get(const Config& config, const std::string& name) const {
    return valueText(find(name), config);
  }

  /// Every parameter in declaration order, with the defaults of a default Config.
  std::vector<ParamInfo> info() const {
    const Config defaults{};
    std::vector<ParamInfo> out;
    for (const Entry& e : entries_) {
      out.push_back({e.name, e.type, valueText(e, defaults), e.doc, e.range.text(), e.unit});
    }
    return out;
  }

 private:
  template <typename T>
  static auto memberAccess(T Config::*member) {
    return [member](auto& c) -> auto& { return c.*member; };
  }

  static Entry entry(const char* name, const char* type, const char* unit, const char* doc,
                     const ParamRange& range) {
    Entry e;
    e.name = name;
    e.type = type;
    e.unit = unit;
    e.doc = doc;
    e.range = range;
    return e;
  }

  static std::string valueText(const Entry& e, const Config& config) {
    if (e.type == "string") return e.get_text(config);
    const double v = e.get_number(config);
    if (e.type == "bool") return v != 0.0 ? "true" : "false";
    if (e.type == "int") return std::to_string(static_cast<long>(v));
    return formatParamValue(v);
  }

  const Entry* findOrNull(const std::string& name) const {
    for (const Entry& e : entries_) {
      if (e.name == name) return &e;
    }
    return nullptr;
  }

  const Entry& find(const std::string& name) const {
    const Entry* e = findOrNull(name);
    if (e == nullptr) throw std::invalid_argument("unknown " + kind_ + " parameter '" + name + "'");
    return *e;
  }

  std::string kind_;
  std::vector<Entry> entries_;
};

}  // namespace aquanav
