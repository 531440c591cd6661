#pragma once
// Option values read by the core library's parsers, with the option named in the error: the
// library's messages never name command-line flags (they serve other callers too), the apps add
// them. parseOption("--up", "w", parseUpAxis) throws 'aer::Error "--up: up axis "w" is ...'.
#include <string>

#include "aer/error.hpp"

namespace aer::app {

template <class Parse>
auto parseOption(const char* option, const std::string& text, Parse parse)
    -> decltype(parse(text)) {
  try {
    return parse(text);
  } catch (const Error& e) {
    throw Error(std::string(option) + ": " + e.what());
  }
}

}  // namespace aer::app
