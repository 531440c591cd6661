#pragma once
// Progress of the apps' long steps on stderr (issue 15): loading, baking, a method's precompute,
// writing. On a terminal, one line overwritten in place; otherwise nothing, unless --progress was
// given (forceProgress), when each stage and every tenth of it gets a line of its own, so that
// logs stay short. Header-only: the apps share no library of their own.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "aer/progress.hpp"

namespace aer::app {

// --progress: report even when stderr is not a terminal.
inline bool& progressForced() {
  static bool forced = false;
  return forced;
}

class Progress {
 public:
  Progress() : terminal_(isatty(fileno(stderr)) == 1), enabled_(terminal_ || progressForced()) {}
  ~Progress() { clear(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Free text (aer bench's stages).
  void show(const std::string& text) {
    if (!enabled_) return;
    if (terminal_) {
      std::fprintf(stderr, "\r\033[K%s", text.c_str());
    } else {
      std::fprintf(stderr, "%s\n", text.c_str());
    }
    std::fflush(stderr);
    shown_ = true;
  }
  // "<what>: <stage> (NN%)", at most once per percent on a terminal and once per tenth otherwise.
  void stage(const std::string& what, const std::string& stage, float done) {
    if (!enabled_) return;
    const int percent = int(std::floor(100.0f * std::fmin(std::fmax(done, 0.0f), 1.0f)));
    const int step = terminal_ ? percent : percent / 10;
    if (what == what_ && stage == stage_ && step == step_) return;
    what_ = what;
    stage_ = stage;
    step_ = step;
    show(what + ": " + stage + " (" + std::to_string(percent) + "%)");
  }
  // A callback for the library's long calls (progress.hpp) that reports under `what`.
  ProgressCallback callback(const std::string& what) {
    if (!enabled_) return {};
    return [this, what](const std::string& s, float done) { stage(what, s, done); };
  }
  // Ends the line in place (terminal); the next output starts clean.
  void clear() {
    if (enabled_ && terminal_ && shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
    what_.clear();
    stage_.clear();
    step_ = -1;
  }

 private:
  bool terminal_;
  bool enabled_;
  bool shown_ = false;
  std::string what_, stage_;
  int step_ = -1;
};

}  // namespace aer::app
