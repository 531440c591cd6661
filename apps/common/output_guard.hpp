#pragma once
// Every output is checked before any work. No command writes over one of its own inputs: `aer
// bake lion.off -o lion.off` would replace the mesh by a .aer, `aer render x.aer -o x.aer` the
// bake by a PNG. The same file is found however it is named (another path, a hard or symbolic
// link), by std::filesystem::equivalent. And a path the write would refuse at the end (a missing
// or unwritable directory, a directory, a device) is refused at the start (io.hpp
// checkWritablePath), not after minutes of baking or drawing.
#include <filesystem>
#include <initializer_list>
#include <string>
#include <system_error>
#include <vector>

#include "aer/error.hpp"
#include "aer/io.hpp"

namespace aer::app {

// Throws aer::Error "<output>: is <input>, an input of this command; write the output elsewhere"
// when output names the same existing file as one of inputs, and checkWritablePath's errors where
// it cannot be written (an empty output, an option not given, is skipped). Call it before any
// work, so that nothing is touched and nobody waits for a failure.
inline void checkOutput(const std::string& output, const std::vector<std::string>& inputs) {
  if (output.empty()) return;
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    std::error_code error;
    if (std::filesystem::equivalent(output, input, error) && !error) {
      throw Error(output + ": is " +
                  (input == output ? std::string("the input") : input + ", an input") +
                  " of this command; write the output elsewhere (the input is left as it is)");
    }
  }
  checkWritablePath(output);
}

}  // namespace aer::app
