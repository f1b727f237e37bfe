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

#include "vine/config_error.hpp"

namespace vine::io {

/// A config file's error, in parts: the file, the line (0: unknown), the dotted key the problem
/// is about ("" where the problem names its keys itself: missing, unknown) and the problem.
/// what() is "FILE:LINE: key.path: problem".
class YamlError : public InvalidInput {
 public:
  YamlError(std::string source, int line, std::string key_path, std::string problem);
  const std::string& source() const { return source_; }
  int line() const { return line_; }
  const std::string& keyPath() const { return key_path_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string source_;
  int line_;
  std::string key_path_;
  std::string problem_;
};

/// A parsed file: its root node and, filled as maps are read, the line of every dotted key.
struct YamlDocument {
  YAML::Node root;
  std::string source;                   // file name used in messages
  std::map<std::string, int> key_lines;  // "spams[1].angle_deg" -> 14

  /// Parses text; throws vine::InvalidInput (source:line: YAML syntax: ...) on bad syntax.
  static YamlDocument parse(const std::string& text, const std::string& source);
  static YamlDocument load(const std::string& path);

  /// The line of `key_path`, else of the nearest enclosing key in the file (a default value
  /// has no line of its own), else 0.
  int lineOf(std::string key_path) const;
  /// A validate() error as a YamlError: this file, the line of its key, its key and problem.
  [[noreturn]] void rethrowWithLocation(const ConfigError& validation_error) const;
  /// The same for an error not yet structured (its key read up to the first ':'; only
  /// sim/src/contact.cpp still throws those).
  [[noreturn]] void rethrowWithLocation(const InvalidInput& validation_error) const;
  /// Runs `validate` (a config struct's validate()) and rethrows its error with the location.
  template <typename Validate>
  void validateWithLines(Validate validate) const {
    try {
      validate();
    } catch (const ConfigError& e) {
      rethrowWithLocation(e);
    } catch (const InvalidInput& e) {
      rethrowWithLocation(e);
    }
  }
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
  /// Throws a YamlError at the line of `at` about `key` (of this map; "" for the map itself).
  [[noreturn]] void fail(const YAML::Node& at, const std::string& key, const std::string& problem) const;
  /// The same at the line of `key` in this map (else of the map).
  [[noreturn]] void failAt(const std::string& key, const std::string& problem) const;
  const YAML::Node& node() const { return node_; }
  YamlDocument& document() const { return document_; }
  const std::string& path() const { return path_; }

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
