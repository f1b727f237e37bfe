#pragma once
// Fast, exact number text: shortest round-trip formatting and strict parsing, used by every
// CSV and JSON writer in Vine (std::to_chars / std::from_chars: no locale, no allocation).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vine/number_text.hpp"

namespace vine::io {

using vine::appendNumber;  // shortest round-trip text (vine/number_text.hpp)
using vine::formatNumber;

/// The whole field as a double (leading/trailing spaces allowed), or nullopt if it is not
/// one number. "nan"/"inf" parse (callers that need finite values check).
std::optional<double> parseNumber(std::string_view field);

/// Splits a CSV line on commas into `fields` (reused buffer; no quoting in Vine's files).
void splitCsvLine(std::string_view line, std::vector<std::string_view>& fields);

}  // namespace vine::io
