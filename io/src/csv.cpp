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

NumericTable parseNumericCsv(const std::string& text, const std::string& source,
                             const std::vector<std::string>& columns, bool allow_extra) {
  NumericTable table;
  table.columns = columns;
  std::string_view rest(text);
  std::size_t line_number = 0;
  std::vector<int> slot_of_field;
  std::vector<std::string_view> fields;
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    const std::string_view line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    ++line_number;
    if (trimmed(line).empty()) continue;
    if (slot_of_field.empty()) {
      if (line_number != 1) throw InvalidInput(source + ":1: the header row is empty");
      slot_of_field = mapHeader(line, source, columns, allow_extra);
      continue;
    }
    splitCsvLine(line, fields);
    if (fields.size() != slot_of_field.size()) {
      throw InvalidInput(location(source, line_number, std::min(fields.size(), slot_of_field.size()) + 1) +
                         "expected " + std::to_string(slot_of_field.size()) + " fields, found " +
                         std::to_string(fields.size()));
    }
    const std::size_t row_start = table.values.size();
    table.values.resize(row_start + columns.size());
    for (std::size_t f = 0; f < fields.size(); ++f) {
      const int slot = slot_of_field[f];
      if (slot < 0) continue;
      const std::optional<double> value = parseNumber(fields[f]);
      if (!value || !std::isfinite(*value)) {
        throw InvalidInput(location(source, line_number, f + 1) + columns[slot] + ": '" +
                           std::string(trimmed(fields[f])) + "' is not a finite number");
      }
      table.values[row_start + slot] = *value;
    }
    table.line_numbers.push_back(line_number);
  }
  if (slot_of_field.empty()) throw InvalidInput(source + ": empty file (no header row)");
  return table;
}

NumericTable readNumericCsv(const std::string& path, const std::vector<std::string>& columns,
                            bool allow_extra) {
  return parseNumericCsv(readTextFile(path), path, columns, allow_extra);
}

}  // namespace vine::io
