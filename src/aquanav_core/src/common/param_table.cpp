#include "aquanav_core/common/param_table.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace aquanav {

bool ParamRange::contains(double v) const {
  if (!only.empty()) return std::find(only.begin(), only.end(), v) != only.end();
  return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

std::string ParamRange::text() const {
  if (!only.empty()) {
    std::string out;
    for (size_t k = 0; k < only.size(); ++k) {
      out += (k == 0 ? "" : k + 1 == only.size() ? " or " : ", ") + formatParamValue(only[k]);
    }
    return out;
  }
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string("in ") + (lo_open ? "(" : "[") + formatParamValue(lo) + ", " +
           formatParamValue(hi) + (hi_open ? ")" : "]");
  }
  if (has_lo) return (lo_open ? "> " : ">= ") + formatParamValue(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + formatParamValue(hi);
  return "";
}

ParamRange ParamRange::above(double lo) {
  return interval(lo, true, std::numeric_limits<double>::infinity(), false);
}

ParamRange ParamRange::atLeast(double lo) {
  return interval(lo, false, std::numeric_limits<double>::infinity(), false);
}

ParamRange ParamRange::between(double lo, double hi) { return interval(lo, false, hi, false); }

ParamRange ParamRange::interval(double lo, bool lo_open, double hi, bool hi_open) {
  ParamRange r;
  r.lo = lo;
  r.hi = hi;
  r.lo_open = lo_open;
  r.hi_open = hi_open;
  return r;
}

ParamRange ParamRange::oneOf(std::vector<double> values) {
  ParamRange r;
  r.only = std::move(values);
  return r;
}

std::string formatParamValue(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

double parseParamDouble(const std::string& name, const std::string& text) {
  const std::string where = "parameter '" + name + "': ";
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    throw std::invalid_argument(where + "'" + text + "' is not a number");
  }
  if (used != text.size() || !std::isfinite(v)) {
    throw std::invalid_argument(where + "'" + text + "' is not a finite number");
  }
  return v;
}

int parseParamInt(const std::string& name, const std::string& text) {
  const std::string where = "parameter '" + name + "': ";
  size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    throw std::invalid_argument(where + "'" + text + "' is not an integer");
  }
  if (used != text.size()) throw std::invalid_argument(where + "'" + text + "' is not an integer");
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    throw std::invalid_argument(where + "'" + text + "' is out of the integer range");
  }
  return static_cast<int>(v);
}

bool parseParamBool(const std::string& name, const std::string& text) {
  if (text == "true" || text == "1") return true;
  if (text == "false" || text == "0") return false;
  throw std::invalid_argument("parameter '" + name + "': '" + text + "' is not true/false");
}

}  // namespace aquanav
