#pragma once
// The --size value of both apps: "WIDTHxHEIGHT" (or "WxH" with a capital X), sides in 1..16384.
#include <cstdint>
#include <cstdio>
#include <string>

#include "aer/error.hpp"

namespace aer::app {

// Throws aer::Error naming `option` on anything else.
inline void parseSizeText(const std::string& text, const char* option, uint32_t& width,
                          uint32_t& height) {
  unsigned w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%u%c%u%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w == 0 || h == 0 || w > 16384 || h > 16384) {
    throw Error(std::string(option) + ": \"" + text +
                "\" is not WIDTHxHEIGHT with sides in 1..16384");
  }
  width = w;
  height = h;
}

}  // namespace aer::app
