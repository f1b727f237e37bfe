#pragma once
// One description per config struct drives reading, writing and the key names (like Drake's
// YAML serialization, drake/common/yaml): a struct is described once by
//
//   template <typename Archive>
//   void describe(Archive& a, RobotLimits& l) {
//     a.field("max_pressure_kpa", l.max_pressure_kpa);
//     a.field("alpha_min", l.alpha_min);
//   }
//
// (found by argument-dependent lookup, in the struct's namespace or in vine::io), and
//   - readYaml<T>(document, presence) reads it strictly: every key of the file must be a
//     field (an unknown key is refused with "did you mean"), a missing key is an error when
//     the field is required and keeps the struct's in-class default when it is optional;
//     every key read records its line (YamlDocument::key_lines) for validate()'s errors;
//   - yamlText(value) writes it back (block maps, lists in flow style, numbers with
//     round-trip precision), so that a written file reads back to the same struct.
// A field is a number, bool, string, fixed-size Eigen vector or std::array of numbers, a
// described struct (a nested map), a std::vector or std::array of described structs (a list
// of maps), or one of the adaptors below for a value spelled differently in the file.
// Custom scalar types add `readScalar(StrictYamlMap&, key, T&)` and `writeScalar(const T&)`
// overloads in their namespace.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "vine/io/numbers.hpp"
#include "vine/io/strict_yaml.hpp"

namespace vine::io {

enum class Presence { kRequired, kOptional };

// ---- adaptors: a field spelled in the file other than its C++ value --------------------

/// Degrees in the file, radians in the struct.
struct Degrees {
  double& radians;
};
/// A number, or the word "none" for +infinity (no limit).
struct NoneIsInfinity {
  double& value;
};
/// An enumeration by name.
template <typename E>
struct EnumName {
  E value;
  const char* name;
};
template <typename E, std::size_t N>
struct Named {
  E& value;
  const EnumName<E> (&names)[N];
};
template <typename E, std::size_t N>
Named<E, N> named(E& value, const EnumName<E> (&names)[N]) {
  return {value, names};
}
/// A value, or `word` for none (desired_feature_px: principal_point).
template <typename T>
struct OrWord {
  std::optional<T>& value;
  const char* word;
};
template <typename T>
OrWord<T> orWord(std::optional<T>& value, const char* word) {
  return {value, word};
}
/// An optional key whose presence the struct keeps (`present`); written only when present.
template <typename T>
struct Flagged {
  T& value;
  bool& present;
};
template <typename T>
Flagged<T> flagged(T& value, bool& present) {
  return {value, present};
}
/// A list of described structs with the name of its items in messages
/// ("spams: must be a list of exactly 3 sPAMs (found 2)").
template <typename List>
struct Listed {
  List& list;
  const char* items;
};
template <typename List>
Listed<List> listed(List& list, const char* items) {
  return {list, items};
}
/// A nested map of fields that are not a struct of their own, described in place:
/// a.field("image_jacobian_per_kpa", group([&](auto& g) { g.field("x", r.x); ... })).
template <typename DescribeFields>
struct Group {
  DescribeFields describe_fields;
};
template <typename DescribeFields>
Group<DescribeFields> group(DescribeFields describe_fields) {
  return {describe_fields};
}
template <typename Archive, typename DescribeFields>
void describe(Archive& a, Group<DescribeFields>& g) {
  g.describe_fields(a);
}
/// A key whose value must be this text (a file format tag).
struct Constant {
  const char* text;
};

// ---- scalars: one key's value read from its map, and written as text ---------------------

inline void readScalar(StrictYamlMap& m, const std::string& key, double& v) { v = m.number(key); }
inline void readScalar(StrictYamlMap& m, const std::string& key, bool& v) { v = m.boolean(key); }
inline void readScalar(StrictYamlMap& m, const std::string& key, std::string& v) { v = m.string(key); }
inline void readScalar(StrictYamlMap& m, const std::string& key, std::int64_t& v) { v = m.integer(key); }
void readScalar(StrictYamlMap& m, const std::string& key, int& v);
void readScalar(StrictYamlMap& m, const std::string& key, Degrees v);
void readScalar(StrictYamlMap& m, const std::string& key, NoneIsInfinity v);
void readScalar(StrictYamlMap& m, const std::string& key, Constant v);
/// A list of strings (a command line).
void readScalar(StrictYamlMap& m, const std::string& key, std::vector<std::string>& v);
/// A list of numbers of any length but 0.
void readScalar(StrictYamlMap& m, const std::string& key, std::vector<double>& v);
/// An integer >= 0.
void readScalar(StrictYamlMap& m, const std::string& key, std::uint64_t& v);
template <int N>
void readScalar(StrictYamlMap& m, const std::string& key, Eigen::Matrix<double, N, 1>& v) {
  const std::vector<double> values = m.numbers(key, N);
  for (int i = 0; i < N; ++i) v[i] = values[static_cast<std::size_t>(i)];
}
template <std::size_t N>
void readScalar(StrictYamlMap& m, const std::string& key, std::array<double, N>& v) {
  const std::vector<double> values = m.numbers(key, N);
  for (std::size_t i = 0; i < N; ++i) v[i] = values[i];
}
template <typename E, std::size_t N>
void readScalar(StrictYamlMap& m, const std::string& key, Named<E, N> v) {
  const std::string text = m.string(key);
  std::string allowed;
  for (const EnumName<E>& entry : v.names) {
    if (text == entry.name) {
      v.value = entry.value;
      return;
    }
    allowed += std::string(allowed.empty() ? "" : ", ") + entry.name;
  }
  m.failAt(key, "'" + text + "' is not one of " + allowed);
}
template <typename T>
void readScalar(StrictYamlMap& m, const std::string& key, OrWord<T> v) {
  const YAML::Node node = m.node()[key];
  if (node.IsScalar() && node.Scalar() == v.word) {
    m.child(key);
    v.value.reset();
    return;
  }
  T value;
  readScalar(m, key, value);
  v.value = value;
}

inline std::string writeScalar(double v) { return formatNumber(v); }
inline std::string writeScalar(bool v) { return v ? "true" : "false"; }
inline std::string writeScalar(int v) { return std::to_string(v); }
inline std::string writeScalar(std::int64_t v) { return std::to_string(v); }
inline std::string writeScalar(std::uint64_t v) { return std::to_string(v); }
/// Plain when YAML reads it back as the same string, else double-quoted.
std::string writeScalar(const std::string& v);
std::string writeScalar(const Degrees& v);
std::string writeScalar(const NoneIsInfinity& v);
inline std::string writeScalar(const Constant& v) { return v.text; }
std::string writeScalar(const std::vector<std::string>& v);
std::string writeScalar(const std::vector<double>& v);
std::string numberList(const double* values, std::size_t count);
template <int N>
std::string writeScalar(const Eigen::Matrix<double, N, 1>& v) {
  return numberList(v.data(), N);
}
template <std::size_t N>
std::string writeScalar(const std::array<double, N>& v) {
  return numberList(v.data(), N);
}
template <typename E, std::size_t N>
std::string writeScalar(const Named<E, N>& v) {
  for (const EnumName<E>& entry : v.names) {
    if (entry.value == v.value) return entry.name;
  }
  return "?";
}
template <typename T>
std::string writeScalar(const OrWord<T>& v) {
  return v.value ? writeScalar(*v.value) : std::string(v.word);
}

/// What a description calls: field (the archive's default presence: the file's, or that of
/// the key holding this map), required, optional. Each archive (reader, writer, key lister)
/// implements visit(key, value, presence).
template <typename Derived>
class Archive {
 public:
  template <typename T>
  void field(const std::string& key, T&& value) {
    static_cast<Derived&>(*this).visit(key, value, std::nullopt);
  }
  template <typename T>
  void required(const std::string& key, T&& value) {
    static_cast<Derived&>(*this).visit(key, value, Presence::kRequired);
  }
  template <typename T>
  void optional(const std::string& key, T&& value) {
    static_cast<Derived&>(*this).visit(key, value, Presence::kOptional);
  }
};

class YamlReader;
class YamlWriter;

namespace internal {
template <typename T, typename = void>
struct IsDescribed : std::false_type {};
template <typename T>
struct IsDescribed<T, std::void_t<decltype(describe(std::declval<YamlReader&>(), std::declval<T&>()))>>
    : std::true_type {};
template <typename T>
struct ListOf : std::false_type {};
template <typename T>
struct ListOf<std::vector<T>> : IsDescribed<T> {};
template <typename T, std::size_t N>
struct ListOf<std::array<T, N>> : IsDescribed<T> {};
template <typename T>
struct IsListed : std::false_type {};
template <typename T>
struct IsListed<Listed<T>> : std::true_type {};
template <typename T>
struct IsFlagged : std::false_type {};
template <typename T>
struct IsFlagged<Flagged<T>> : std::true_type {};
template <typename T>
struct FixedSize : std::false_type {};
template <typename T, std::size_t N>
struct FixedSize<std::array<T, N>> : std::true_type {};
}  // namespace internal

// ---- reading ----------------------------------------------------------------------------

/// Reads the fields of one YAML map; `presence` is the default of fields not marked.
class YamlReader : public Archive<YamlReader> {
 public:
  static constexpr bool kReading = true;
  YamlReader(StrictYamlMap& map, Presence presence) : map_(map), presence_(presence) {}


  /// Reads a described struct from `map`, then refuses any key it did not read.
  template <typename T>
  static void readStruct(StrictYamlMap& map, T& value, Presence presence) {
    YamlReader reader(map, presence);
    describe(reader, value);
    map.rejectUnknownKeys();
  }

 private:
  friend class Archive<YamlReader>;
  template <typename T>
  void visit(const std::string& key, T& value, std::optional<Presence> presence) {
    read(key, value, presence.value_or(presence_));
  }
  template <typename T>
  void read(const std::string& key, T& value, Presence presence) {
    if constexpr (internal::IsFlagged<std::remove_cv_t<T>>::value) {
      value.present = map_.has(key);
      if (value.present) readValue(key, value.value, Presence::kOptional);
    } else {
      if (presence == Presence::kOptional && !map_.has(key)) return;
      readValue(key, value, presence);
    }
  }
  // A nested map's or list's fields default to the presence of the key that holds them.
  template <typename T>
  void readValue(const std::string& key, T& value, Presence presence) {
    using V = std::remove_cv_t<std::remove_reference_t<T>>;
    if constexpr (internal::IsDescribed<V>::value) {
      StrictYamlMap child = map_.map(key);
      readStruct(child, value, presence);
    } else if constexpr (internal::ListOf<V>::value) {
      readList(key, value, "items", presence);
    } else if constexpr (internal::IsListed<V>::value) {
      readList(key, value.list, value.items, presence);
    } else {
      readScalar(map_, key, value);
    }
  }
  template <typename List>
  void readList(const std::string& key, List& list, const std::string& item_name, Presence presence) {
    const YAML::Node items = map_.child(key);
    if constexpr (internal::FixedSize<List>::value) {
      if (!items.IsSequence() || items.size() != list.size()) {
        map_.fail(items, key, "must be a list of exactly " + std::to_string(list.size()) + " " + item_name + " (found " +
                                  std::to_string(items.IsSequence() ? items.size() : 0) + ")");
      }
    } else {
      if (!items.IsSequence()) map_.fail(items, key, "must be a list");
      list.resize(items.size());
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = map_.qualified(key) + "[" + std::to_string(i) + "]";
      map_.document().key_lines[path] = items[i].Mark().line + 1;
      StrictYamlMap item(map_.document(), items[i], path);
      readStruct(item, list[i], presence);
    }
  }

  StrictYamlMap& map_;
  Presence presence_;
};

/// A whole file into a described struct (unknown keys refused).
template <typename T>
T readYaml(YamlDocument& document, Presence presence, T value = T{}) {
  StrictYamlMap root = StrictYamlMap::root(document);
  YamlReader::readStruct(root, value, presence);
  return value;
}

// ---- writing ----------------------------------------------------------------------------

/// Writes the fields of one map: block style at `indent`, or flow style ({k: v, ...}).
class YamlWriter : public Archive<YamlWriter> {
 public:
  static constexpr bool kReading = false;
  YamlWriter(std::string& out, int indent, bool flow) : out_(out), indent_(indent), flow_(flow) {}


  /// A described struct's fields; `flow` for a list item or a map inside a flow map.
  template <typename T>
  static void writeStruct(std::string& out, const T& value, int indent, bool flow) {
    YamlWriter writer(out, indent, flow);
    if (flow) out += '{';
    describe(writer, const_cast<T&>(value));  // the writer only reads the fields
    if (flow) out += '}';
  }

 private:
  friend class Archive<YamlWriter>;
  template <typename T>
  void visit(const std::string& key, const T& value, std::optional<Presence>) {
    write(key, value);
  }
  template <typename T>
  void write(const std::string& key, const T& value) {
    using V = std::remove_cv_t<std::remove_reference_t<T>>;
    if constexpr (internal::IsFlagged<V>::value) {
      if (value.present) write(key, value.value);
    } else if constexpr (internal::IsListed<V>::value) {
      write(key, value.list);
    } else {
      writeKeyAndValue(key, value);
    }
  }
  template <typename V>
  void writeKeyAndValue(const std::string& key, const V& value) {
    beginKey(key);
    if constexpr (internal::IsDescribed<V>::value) {
      if (flow_) {
        out_ += ' ';
        writeStruct(out_, value, 0, true);
      } else {
        out_ += '\n';
        writeStruct(out_, value, indent_ + 2, false);
        return;
      }
    } else if constexpr (internal::ListOf<V>::value) {
      if (flow_) {
        out_ += " [";
        for (std::size_t i = 0; i < value.size(); ++i) {
          if (i) out_ += ", ";
          writeStruct(out_, value[i], 0, true);
        }
        out_ += ']';
      } else {
        out_ += value.size() == 0 ? " []\n" : "\n";
        for (const auto& item : value) {
          out_.append(static_cast<std::size_t>(indent_ + 2), ' ');
          out_ += "- ";
          writeStruct(out_, item, 0, true);
          out_ += '\n';
        }
        return;
      }
    } else {
      out_ += ' ';
      out_ += writeScalar(value);
    }
    if (!flow_) out_ += '\n';
  }
  void beginKey(const std::string& key) {
    if (flow_) {
      if (!first_) out_ += ", ";
    } else {
      out_.append(static_cast<std::size_t>(indent_), ' ');
    }
    first_ = false;
    out_ += key;
    out_ += ':';
  }

  std::string& out_;
  int indent_;
  bool flow_;
  bool first_ = true;
};

/// A described struct as a YAML file's text.
template <typename T>
std::string yamlText(const T& value) {
  std::string out;
  YamlWriter::writeStruct(out, value, 0, false);
  return out;
}

/// Every dotted key a described struct has (list items as key[]), for tests and docs.
class YamlKeyLister : public Archive<YamlKeyLister> {
 public:
  static constexpr bool kReading = false;
  explicit YamlKeyLister(std::vector<std::string>& keys, std::string prefix = "")
      : keys_(keys), prefix_(std::move(prefix)) {}

 private:
  friend class Archive<YamlKeyLister>;
  template <typename T>
  void visit(const std::string& key, T& value, std::optional<Presence>) {
    add(key, value);
  }
  template <typename T>
  void add(const std::string& key, T& value) {
    using V = std::remove_cv_t<std::remove_reference_t<T>>;
    if constexpr (internal::IsFlagged<V>::value) {
      add(key, value.value);
    } else if constexpr (internal::IsListed<V>::value) {
      add(key, value.list);
    } else {
      addKey(key, value);
    }
  }
  template <typename V>
  void addKey(const std::string& key, V& value) {
    const std::string path = prefix_.empty() ? key : prefix_ + "." + key;
    keys_.push_back(path);
    if constexpr (internal::IsDescribed<V>::value) {
      YamlKeyLister nested(keys_, path);
      describe(nested, value);
    } else if constexpr (internal::ListOf<V>::value) {
      typename V::value_type item{};
      YamlKeyLister nested(keys_, path + "[]");
      describe(nested, item);
    }
  }
  std::vector<std::string>& keys_;
  std::string prefix_;
};

template <typename T>
std::vector<std::string> yamlKeys(T value = T{}) {
  std::vector<std::string> keys;
  YamlKeyLister lister(keys);
  describe(lister, value);
  return keys;
}

}  // namespace vine::io
