#pragma once
// Numeric CSV files with a header row (the batch kinematics and calibration data formats).
// Errors name the file, the line and the column: "in.csv:12:3: p2_kpa: 'abc' is not a number".
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace vine::io {

struct NumericTable {
  std::vector<std::string> columns;  // the requested columns, in the requested order
  std::vector<double> values;        // row-major, rows() x columns.size()
  std::vector<std::size_t> line_numbers;  // 1-based file line of each row (for messages)

  std::size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
  double at(std::size_t row, std::size_t column) const {
    return values[row * columns.size() + column];
  }
};

/// Reads the named columns (the header may hold them in any order; other columns are an
/// error unless `allow_extra_columns`). Every field must be a finite number. Blank lines are
/// skipped. Throws vine::InvalidInput (file:line:column: column name: problem).
NumericTable readNumericCsv(const std::string& path, const std::vector<std::string>& columns,
                            bool allow_extra_columns = false);

/// Same, from text (`source_name` stands in for the file name in messages).
NumericTable parseNumericCsv(const std::string& text, const std::string& source_name,
                             const std::vector<std::string>& columns,
                             bool allow_extra_columns = false);

/// The parser behind both, a line at a time, for a caller that answers each row as it reads
/// it (`vine kinematics fk --input -`): the first line is the header, every later non-blank
/// line a row; messages as above, with the line numbers counted here.
class NumericCsvLineParser {
 public:
  NumericCsvLineParser(std::string source_name, std::vector<std::string> columns, bool allow_extra_columns = false);
  /// True if `line` was a row: its values (in the requested column order) appended to `values`.
  bool parseLine(std::string_view line, std::vector<double>& values);
  std::size_t lineNumber() const { return line_number_; }  // of the line parsed last
  bool sawHeader() const { return !slot_of_field_.empty(); }
  const std::string& sourceName() const { return source_; }

 private:
  std::string source_;
  std::vector<std::string> columns_;
  bool allow_extra_;
  std::size_t line_number_ = 0;
  std::vector<int> slot_of_field_;  // per header field: the requested column it fills, or -1
  std::vector<std::string_view> fields_;
};

/// Reads a whole file; throws vine::InvalidInput naming the file if it cannot be read.
std::string readTextFile(const std::string& path);

/// Writes `text` to `path` atomically (temporary file in the same folder, then rename), so a
/// failure never leaves a partial file. Throws vine::InvalidInput naming the file.
void writeTextFileAtomically(const std::string& path, const std::string& text);

}  // namespace vine::io
