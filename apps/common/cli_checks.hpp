#pragma once
// Number checks for CLI11 options whose messages read as a person would write them: "--distance:
// must be a positive number, got -1", "--fov: must be in [1, 179], got 200". CLI11's own
// PositiveNumber printed the whole 309-digit largest double as its upper bound.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>

namespace aer::app {

// %g for real numbers; integers as they are (100000000, not 1e+08).
template <class T>
std::string shortNumber(T x) {
  if constexpr (std::is_integral_v<T>) {
    return std::to_string(x);
  } else {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", double(x));
    return buffer;
  }
}

// A value > 0 (and finite).
inline CLI::Validator positiveNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return "must be a number, got " + text;
        if (!(value > 0.0) || !std::isfinite(value))
          return "must be a positive number, got " + text;
        return std::string();
      },
      "POSITIVE");
}

// A value in [lo, hi].
template <class T>
CLI::Validator numberIn(T lo, T hi) {
  const std::string bounds = "[" + shortNumber(lo) + ", " + shortNumber(hi) + "]";
  return CLI::Validator(
      [lo, hi, bounds](std::string& text) -> std::string {
        T value{};
        if (!CLI::detail::lexical_cast(text, value))
          return "must be a number in " + bounds + ", got " + text;
        if (!(value >= lo && value <= hi)) return "must be in " + bounds + ", got " + text;
        return std::string();
      },
      "in " + bounds);
}

}  // namespace aer::app
