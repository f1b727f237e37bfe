#include "vine/io/csv.hpp"

#include <filesystem>

#include "vine/io/data_path.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>

#include "vine/demand.hpp"
#include "vine/io/numbers.hpp"

namespace vine::io {
namespace {

std::string location(const std::string& source, std::size_t line, std::size_t column) {
  return source + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
}

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// For each header field, the index of the requested column it fills (or -1 if extra).
std::vector<int> mapHeader(std::string_view header, const std::string& source,
                           const std::vector<std::string>& columns, bool allow_extra) {
  std::vector<std::string_view> fields;
  splitCsvLine(header, fields);
  std::vector<int> slot_of_field(fields.size(), -1);
  std::vector<bool> seen(columns.size(), false);
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const std::string_view name = trimmed(fields[f]);
    std::size_t c = 0;
    while (c < columns.size() && columns[c] != name) ++c;
    if (c == columns.size()) {
      if (allow_extra) continue;
      throw InvalidInput(location(source, 1, f + 1) + "unknown column '" + std::string(name) +
                         "' (expected " + std::to_string(columns.size()) + " columns)");
    }
    if (seen[c]) throw InvalidInput(location(source, 1, f + 1) + "duplicate column '" +
                                    std::string(name) + "'");
    seen[c] = true;
    slot_of_field[f] = static_cast<int>(c);
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (!seen[c]) throw InvalidInput(source + ":1: missing column '" + columns[c] + "'");
  }
  return slot_of_field;
}

}  // namespace

std::string readTextFile(const std::string& path) {
  std::ifstream in(resolveDataPath(path), std::ios::binary);
  if (!in) {
    std::string where;
    if (!std::filesystem::path(path).is_absolute()) {
      for (const std::string& dir : dataDirectories()) where += (where.empty() ? " (nor in " : ", ") + dir;
      where += where.empty() ? "" : ")";
    }
    throw InvalidInput(path + ": cannot open for reading: " + std::strerror(errno) + where);
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void writeTextFileAtomically(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InvalidInput(path + ": cannot open for writing: " + std::strerror(errno));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out) {
      std::remove(temporary.c_str());
      throw InvalidInput(path + ": write failed");
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw InvalidInput(path + ": cannot write: " + std::strerror(errno));
  }
}

NumericCsvLineParser::NumericCsvLineParser(std::string source_name, std::vector<std::string> columns,
                                           bool allow_extra_columns)
    : source_(std::move(source_name)), columns_(std::move(columns)), allow_extra_(allow_extra_columns) {}

bool NumericCsvLineParser::parseLine(std::string_view line, std::vector<double>& values) {
  ++line_number_;
  // A UTF-8 byte-order mark (spreadsheets write one) is not part of the first column's name.
  constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
  if (line_number_ == 1 && line.substr(0, kByteOrderMark.size()) == kByteOrderMark) {
    line.remove_prefix(kByteOrderMark.size());
  }
  if (trimmed(line).empty()) return false;
  if (slot_of_field_.empty()) {
    if (line_number_ != 1) throw InvalidInput(source_ + ":1: the header row is empty");
    slot_of_field_ = mapHeader(line, source_, columns_, allow_extra_);
    return false;
  }
  splitCsvLine(line, fields_);
  if (fields_.size() != slot_of_field_.size()) {
    throw InvalidInput(location(source_, line_number_, std::min(fields_.size(), slot_of_field_.size()) + 1) +
                       "expected " + std::to_string(slot_of_field_.size()) + " fields, found " +
                       std::to_string(fields_.size()));
  }
  const std::size_t row_start = values.size();
  values.resize(row_start + columns_.size());
  for (std::size_t f = 0; f < fields_.size(); ++f) {
    const int slot = slot_of_field_[f];
    if (slot < 0) continue;
    const std::optional<double> value = parseNumber(fields_[f]);
    if (!value || !std::isfinite(*value)) {
      values.resize(row_start);
      throw InvalidInput(location(source_, line_number_, f + 1) + columns_[slot] + ": '" +
                         std::string(trimmed(fields_[f])) + "' is not a finite number");
    }
    values[row_start + slot] = *value;
  }
  return true;
}

NumericTable parseNumericCsv(const std::string& text, const std::string& source,
                             const std::vector<std::string>& columns, bool allow_extra) {
  NumericCsvLineParser parser(source, columns, allow_extra);
  NumericTable table;
  table.columns = columns;
  std::string_view rest(text);
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    const std::string_view line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    if (parser.parseLine(line, table.values)) table.line_numbers.push_back(parser.lineNumber());
  }
  if (!parser.sawHeader()) throw InvalidInput(source + ": empty file (no header row)");
  return table;
}

NumericTable readNumericCsv(const std::string& path, const std::vector<std::string>& columns,
                            bool allow_extra) {
  return parseNumericCsv(readTextFile(path), path, columns, allow_extra);
}

}  // namespace vine::io
