#pragma once
/// \file
/// Number formatting: one place for every writer and message.

#include <string>

namespace gearvib::io {

/// The shortest text that reads back as `value` (std::to_chars); "nan", "inf", "-inf".
std::string format_number(double value);
/// `value` through a printf conversion with one double argument, e.g. format("%.2f Hz", f).
std::string format(const char* printf_format, double value);
/// 100·`fraction` with `digits` decimals and " %": percent(0.123, 1) is "12.3 %".
std::string percent(double fraction, int digits = 0);
/// An integer with thousands separated by commas: 172,859.
std::string with_commas(long long value);

}  // namespace gearvib::io
