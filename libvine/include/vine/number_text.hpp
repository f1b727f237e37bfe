#pragma once
// Shortest round-trip text of a double (std::to_chars: no locale, no allocation beyond the
// output), used in every message and every CSV/JSON writer so numbers read back exactly.
#include <string>

namespace vine {

void appendNumber(std::string& out, double value);
std::string formatNumber(double value);

}  // namespace vine
