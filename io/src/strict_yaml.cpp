#include "vine/io/strict_yaml.hpp"

#include <cmath>

#include "vine/demand.hpp"
#include "vine/io/closest_name.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"

namespace vine::io {
namespace {

std::optional<double> parseYamlNumber(const std::string& text) {
  if (text == ".nan" || text == ".NaN" || text == ".NAN") return std::nan("");
  if (text == ".inf" || text == "+.inf" || text == ".Inf") return HUGE_VAL;
  if (text == "-.inf" || text == "-.Inf") return -HUGE_VAL;
  return parseNumber(text);
}

int lineOfNode(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

std::string located(const std::string& source, int line) {
  return line > 0 ? source + ":" + std::to_string(line) : source;
}

}  // namespace

YamlError::YamlError(std::string source, int line, std::string key_path, std::string problem)
    : InvalidInput(located(source, line) + ": " + (key_path.empty() ? "" : key_path + ": ") + problem),
      source_(std::move(source)),
      line_(line),
      key_path_(std::move(key_path)),
      problem_(std::move(problem)) {}

YamlDocument YamlDocument::parse(const std::string& text, const std::string& source) {
  YamlDocument document;
  document.source = source;
  try {
    document.root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw YamlError(source, e.mark.line + 1, "", "YAML syntax: " + e.msg);
  }
  return document;
}

YamlDocument YamlDocument::load(const std::string& path) { return parse(readTextFile(path), path); }

int YamlDocument::lineOf(std::string key_path) const {
  for (;;) {
    const auto line = key_lines.find(key_path);
    if (line != key_lines.end()) return line->second;
    const std::size_t parent = key_path.find_last_of(".[");
    if (parent == std::string::npos || parent == 0) return 0;
    key_path.resize(parent);
  }
}

void YamlDocument::rethrowWithLocation(const ConfigError& e) const {
  throw YamlError(source, lineOf(e.keyPath()), e.keyPath(), e.problem());
}

void YamlDocument::rethrowWithLocation(const InvalidInput& e) const {
  const std::string message = e.what();
  const std::size_t colon = message.find(": ");
  if (colon == std::string::npos) throw YamlError(source, 0, "", message);
  const std::string key = message.substr(0, colon);
  throw YamlError(source, lineOf(key), key, message.substr(colon + 2));
}

StrictYamlMap::StrictYamlMap(YamlDocument& document, const YAML::Node& node, std::string path)
    : document_(document), node_(node), path_(std::move(path)) {
  if (!node_.IsMap()) {
    if (path_.empty()) throw YamlError(document_.source, lineOfNode(node_), "", "the file must be a YAML mapping");
    throw YamlError(document_.source, lineOfNode(node_), path_, "must be a mapping");
  }
}

std::vector<std::string> StrictYamlMap::unusedKeys() const {
  std::vector<std::string> keys;
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (!used_.count(key)) keys.push_back(key);
  }
  return keys;
}

YAML::Node StrictYamlMap::child(const std::string& key) {
  asked_.insert(key);
  const YAML::Node value = node_[key];
  if (!value) {
    // A misspelled key: name the unknown key beside the missing one, where it is.
    if (const auto typo = closestName(key, unusedKeys())) {
      fail(keyNode(*typo), "", "missing key '" + qualified(key) + "': unknown key '" + qualified(*typo) +
                                   "' instead (did you mean '" + key + "'?)");
    }
    fail(node_, "", "missing key '" + qualified(key) + "'");
  }
  used_.insert(key);
  document_.key_lines[qualified(key)] = value.Mark().line + 1;
  return value;
}

double StrictYamlMap::number(const std::string& key) {
  const YAML::Node value = child(key);
  if (!value.IsScalar()) fail(value, key, "must be a number");
  const std::optional<double> parsed = parseYamlNumber(value.Scalar());
  if (!parsed) fail(value, key, "'" + value.Scalar() + "' is not a number");
  if (!std::isfinite(*parsed)) fail(value, key, "must be finite");
  return *parsed;
}

std::string StrictYamlMap::string(const std::string& key) {
  const YAML::Node value = child(key);
  if (!value.IsScalar()) fail(value, key, "must be a string");
  return value.Scalar();
}

bool StrictYamlMap::boolean(const std::string& key) {
  const YAML::Node value = child(key);
  const std::string s = value.IsScalar() ? value.Scalar() : "";
  if (s == "true") return true;
  if (s == "false") return false;
  fail(value, key, "must be true or false");
}

std::int64_t StrictYamlMap::integer(const std::string& key) {
  const double v = number(key);
  if (v != std::floor(v) || std::abs(v) > 9e15) fail(node_[key], key, "must be an integer");
  return static_cast<std::int64_t>(v);
}

std::vector<double> StrictYamlMap::numbers(const std::string& key, std::size_t count) {
  const YAML::Node value = child(key);
  if (!value.IsSequence() || value.size() != count) {
    fail(value, key, "must be a list of " + std::to_string(count) + " numbers");
  }
  std::vector<double> out;
  for (std::size_t k = 0; k < count; ++k) {
    const std::optional<double> parsed = value[k].IsScalar() ? parseYamlNumber(value[k].Scalar()) : std::nullopt;
    if (!parsed || !std::isfinite(*parsed)) fail(value[k], key + "[" + std::to_string(k) + "]", "must be a finite number");
    out.push_back(*parsed);
  }
  return out;
}

void StrictYamlMap::read(const std::string& key, double& value) {
  if (has(key)) value = number(key);
}
void StrictYamlMap::read(const std::string& key, std::string& value) {
  if (has(key)) value = string(key);
}
void StrictYamlMap::read(const std::string& key, bool& value) {
  if (has(key)) value = boolean(key);
}
void StrictYamlMap::read(const std::string& key, int& value) {
  if (has(key)) value = static_cast<int>(integer(key));
}

void StrictYamlMap::rejectUnknownKeys() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (!used_.count(key)) {
      std::vector<std::string> absent_keys;  // looked for but not in the file: what a typo may have meant
      for (const std::string& asked : asked_) {
        if (!node_[asked]) absent_keys.push_back(asked);
      }
      fail(entry.first, "", "unknown key '" + qualified(key) + "'" + didYouMean(key, absent_keys));
    }
  }
}

YAML::Node StrictYamlMap::keyNode(const std::string& key) const {
  for (const auto& entry : node_) {
    if (entry.first.as<std::string>() == key) return entry.first;
  }
  return node_;
}

void StrictYamlMap::fail(const YAML::Node& at, const std::string& key, const std::string& problem) const {
  throw YamlError(document_.source, lineOfNode(at), key.empty() ? "" : qualified(key), problem);
}

void StrictYamlMap::failAt(const std::string& key, const std::string& problem) const {
  const YAML::Node value = node_[key];
  fail(value ? value : node_, key, problem);
}

}  // namespace vine::io
