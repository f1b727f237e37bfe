#include "vine/io/yaml_archive.hpp"

#include <limits>

#include "vine/angles.hpp"

namespace vine::io {

void readScalar(StrictYamlMap& m, const std::string& key, int& v) {
  const std::int64_t value = m.integer(key);
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
    m.failAt(key, "must be an integer in the range of int");
  }
  v = static_cast<int>(value);
}

void readScalar(StrictYamlMap& m, const std::string& key, Degrees v) { v.radians = m.number(key) * kPi / 180.0; }

void readScalar(StrictYamlMap& m, const std::string& key, NoneIsInfinity v) {
  const YAML::Node node = m.node()[key];
  if (node.IsScalar() && node.Scalar() == "none") {
    m.child(key);
    v.value = std::numeric_limits<double>::infinity();
  } else {
    v.value = m.number(key);
  }
}

void readScalar(StrictYamlMap& m, const std::string& key, Constant v) {
  if (m.string(key) != v.text) m.failAt(key, std::string("must be ") + v.text);
}

void readScalar(StrictYamlMap& m, const std::string& key, std::vector<std::string>& v) {
  const YAML::Node list = m.child(key);
  if (!list.IsSequence()) m.fail(list, key, "must be a list");
  v.clear();
  for (std::size_t i = 0; i < list.size(); ++i) {  // scalars only (a map here once escaped as a yaml-cpp error)
    if (!list[i].IsScalar()) m.fail(list[i], key + "[" + std::to_string(i) + "]", "must be a string");
    v.push_back(list[i].Scalar());
  }
}

void readScalar(StrictYamlMap& m, const std::string& key, std::vector<double>& v) {
  const YAML::Node list = m.node()[key];
  if (!list.IsSequence() || list.size() == 0) m.failAt(key, "must be a non-empty list of numbers");
  v = m.numbers(key, list.size());
}

void readScalar(StrictYamlMap& m, const std::string& key, std::uint64_t& v) {
  const std::int64_t value = m.integer(key);
  if (value < 0) m.failAt(key, "must be >= 0");
  v = static_cast<std::uint64_t>(value);
}

std::string writeScalar(const std::vector<double>& v) { return numberList(v.data(), v.size()); }

std::string writeScalar(const std::vector<std::string>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + writeScalar(v[i]);
  return out + ']';
}

std::string writeScalar(const std::string& v) {
  const bool plain = !v.empty() && v.find_first_of(":#{}[],&*!|>'\"%@`\n") == std::string::npos &&
                     v.front() != ' ' && v.back() != ' ' && v.front() != '-' && v.front() != '?' &&
                     YAML::Load(v).IsScalar() && YAML::Load(v).Scalar() == v && v != "null" && v != "~" &&
                     v != "true" && v != "false";
  if (plain) return v;
  std::string quoted = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') quoted += '\\';
    if (c == '\n') {
      quoted += "\\n";
      continue;
    }
    quoted += c;
  }
  return quoted + '"';
}

std::string writeScalar(const Degrees& v) { return formatNumber(v.radians * 180.0 / kPi); }

std::string writeScalar(const NoneIsInfinity& v) { return std::isinf(v.value) && v.value > 0 ? "none" : formatNumber(v.value); }

std::string numberList(const double* values, std::size_t count) {
  std::string out = "[";
  for (std::size_t i = 0; i < count; ++i) {
    if (i) out += ", ";
    appendNumber(out, values[i]);
  }
  return out + ']';
}

}  // namespace vine::io
