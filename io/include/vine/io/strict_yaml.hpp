#pragma once
// Strict YAML reading for every Vine config file: unknown keys are errors, every error names
// the file, the line and the dotted key ("valves.yaml:4: watchdog.hold_after_ms: must be > 0").
// Optional keys take the option struct's in-class default when absent.
#include <yaml-cpp/yaml.h>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace vine::io {

/// A parsed file: its root node and, filled as maps are read, the line of every dotted key.
struct YamlDocument {
  YAML::Node root;
  std::string source;                   // file name used in messages
  std::map<std::string, int> key_lines;  // "spams[1].angle_deg" -> 14

  /// Parses text; throws vine::InvalidInput (source:line: YAML syntax: ...) on bad syntax.
  static YamlDocument parse(const std::string& text, const std::string& source);
  static YamlDocument load(const std::string& path);

  /// Rethrows a validate() error ("key: problem") with "source:line: " in front.
  [[noreturn]] void rethrowWithLocation(const std::exception& validation_error) const;
};

class StrictYamlMap {
 public:
  /// `path` is the dotted prefix of this map ("" for the root).
  StrictYamlMap(YamlDocument& document, const YAML::Node& node, std::string path);
  static StrictYamlMap root(YamlDocument& document) { return {document, document.root, ""}; }

  bool has(const std::string& key) const {
    asked_.insert(key);
    return static_cast<bool>(node_[key]);
  }
  YAML::Node child(const std::string& key);  // required
  StrictYamlMap map(const std::string& key) { return {document_, child(key), qualified(key)}; }

  double number(const std::string& key);                 // required, finite
  std::string string(const std::string& key);            // required
  bool boolean(const std::string& key);                  // required
  std::int64_t integer(const std::string& key);          // required
  std::vector<double> numbers(const std::string& key, std::size_t count);  // a list of `count`

  /// Optional variants: leave `value` unchanged when the key is absent.
  void read(const std::string& key, double& value);
  void read(const std::string& key, std::string& value);
  void read(const std::string& key, bool& value);
  void read(const std::string& key, int& value);

  std::string qualified(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  /// Call after reading every expected key: any other key is an error.
  void rejectUnknownKeys() const;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const;
  const YAML::Node& node() const { return node_; }

 private:
  std::vector<std::string> unusedKeys() const;   // keys of this map not read (yet)
  YAML::Node keyNode(const std::string& key) const;  // the key itself (its line), else the map

  YamlDocument& document_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
  mutable std::set<std::string> asked_;  // keys looked for (has, child): the names a typo is checked against
};

}  // namespace vine::io
