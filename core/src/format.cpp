#include "gearvib/core/format.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace gearvib::io {

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string format(const char* printf_format, double value) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, printf_format, value);
  return buffer;
}

std::string percent(double fraction, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f %%", digits, 100.0 * fraction);
  return buffer;
}

std::string with_commas(long long value) {
  std::string s = std::to_string(value);
  const int first = s[0] == '-' ? 1 : 0;
  for (int i = static_cast<int>(s.size()) - 3; i > first; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

}  // namespace gearvib::io
