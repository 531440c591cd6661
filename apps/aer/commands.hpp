#pragma once
// The aer subcommands. Each registers itself on the CLI11 app; its callback throws aer::Error on
// bad input, which main() turns into "aer: <message>" and exit status 1.
#include <CLI/CLI.hpp>
#include <chrono>
#include <string>

namespace aer::cli {

void registerGen(CLI::App& app);
void registerInfo(CLI::App& app);
void registerBake(CLI::App& app);
void registerRender(CLI::App& app);
void registerCompare(CLI::App& app);
void registerDebugExport(CLI::App& app);
void registerExport(CLI::App& app);
void registerEval(CLI::App& app);
void registerBench(CLI::App& app);
void registerMap(CLI::App& app);

// `aer info` of a .aer file (cmd_bake.cpp): parameters, levels, sizes; JSON with json.
void printAerInfo(const std::string& path, bool json);

// Wall-clock seconds since construction.
class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace aer::cli
