// Numeric CSV reading: columns by name, errors with file:line:column, exact numbers.
#include <gtest/gtest.h>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"

namespace vine::io {
namespace {

const std::vector<std::string> kColumns = {"alpha", "p1_kpa"};

std::string errorOf(const std::string& text) {
  try {
    parseNumericCsv(text, "in.csv", kColumns);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, ReadsColumnsInAnyOrderAndSkipsBlankLines) {
  const NumericTable t = parseNumericCsv("p1_kpa,alpha\r\n1.5,0.25\n\n2,1e-1\n", "in.csv", kColumns);
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.at(0, 0), 0.25);
  EXPECT_EQ(t.at(0, 1), 1.5);
  EXPECT_EQ(t.at(1, 0), 0.1);
  EXPECT_EQ(t.line_numbers[1], 4u);
}

// Spreadsheets save "CSV UTF-8" with a byte-order mark: it is not part of the first name.
TEST(Csv, AByteOrderMarkIsNotPartOfTheHeader) {
  const NumericTable t = parseNumericCsv("\xEF\xBB\xBF" "alpha,p1_kpa\n0.5,2\n", "in.csv", kColumns);
  ASSERT_EQ(t.rows(), 1u);
  EXPECT_EQ(t.at(0, 0), 0.5);
  EXPECT_EQ(errorOf("\xEF\xBB\xBF" "alpha,x\n"), "in.csv:1:2: unknown column 'x' (expected 2 columns)");
  EXPECT_EQ(errorOf("alpha,p1_kpa\n\xEF\xBB\xBF" "1,2\n"), "in.csv:2:1: alpha: '\xEF\xBB\xBF" "1' is not a finite number");
}

TEST(Csv, ErrorsNameLineAndColumn) {
  EXPECT_EQ(errorOf("alpha\n1\n"), "in.csv:1: missing column 'p1_kpa'");
  EXPECT_EQ(errorOf("alpha,p1_kpa,x\n"), "in.csv:1:3: unknown column 'x' (expected 2 columns)");
  EXPECT_EQ(errorOf("alpha,p1_kpa\n1,2\n1,abc\n"), "in.csv:3:2: p1_kpa: 'abc' is not a finite number");
  EXPECT_EQ(errorOf("alpha,p1_kpa\nnan,2\n"), "in.csv:2:1: alpha: 'nan' is not a finite number");
  EXPECT_EQ(errorOf("alpha,p1_kpa\n1,2,3\n"), "in.csv:2:3: expected 2 fields, found 3");
  EXPECT_EQ(errorOf("alpha,p1_kpa\n1\n"), "in.csv:2:2: expected 2 fields, found 1");
  EXPECT_EQ(errorOf(""), "in.csv: empty file (no header row)");
}

TEST(Numbers, RoundTripIsExactAndParsingIsStrict) {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-300, 6.02214076e23, 0.0}) {
    EXPECT_EQ(parseNumber(formatNumber(v)).value(), v);
  }
  EXPECT_FALSE(parseNumber("1.5x"));
  EXPECT_FALSE(parseNumber(""));
  EXPECT_FALSE(parseNumber("1,5"));
  EXPECT_EQ(parseNumber(" +2 ").value(), 2.0);
}

}  // namespace
}  // namespace vine::io
