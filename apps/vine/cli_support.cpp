#include "cli_support.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "vine/demand.hpp"
#include "vine/io/numbers.hpp"

namespace vine::cli {

// `names` empty: any count of unnamed numbers.
std::vector<double> parseNumberList(const std::string& text, const std::string& option,
                                    const std::vector<std::string>& names, const std::string& expected) {
  std::vector<std::string_view> fields;
  io::splitCsvLine(text, fields);
  if (names.empty() ? text.empty() : fields.size() != names.size()) {
    throw InvalidInput(option + ": expected " + expected + ", got '" + text + "'");
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string field = (names.empty() ? "" : names[i] + " ") + "'" + std::string(fields[i]) + "'";
    const std::optional<double> value = io::parseNumber(fields[i]);
    if (!value) throw InvalidInput(option + ": " + field + " is not a number");
    if (!std::isfinite(*value)) throw InvalidInput(option + ": " + field + " is not a finite number");
    values.push_back(*value);
  }
  return values;
}

std::vector<double> parseNumberList(const std::string& text, const std::string& option) {
  return parseNumberList(text, option, {}, "comma-separated numbers");
}

Pressures parsePressureList(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseNumberList(text, option, {"p1", "p2", "p3"}, "three pressures P1,P2,P3 in kPa");
  return Pressures(v[0], v[1], v[2]);
}

void printJson(const nlohmann::json& object) { std::cout << object.dump() << std::endl; }

}  // namespace vine::cli
