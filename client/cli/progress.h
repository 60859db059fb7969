// progress.h: a one-line progress bar on stderr for long skeletonize runs.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "ogskel/core/run_control.h"

namespace ogskel::cli {

class ProgressBar {
 public:
  // Draws only when `enabled` and once the run has taken longer than `delay`.
  ProgressBar(bool enabled, std::string label, std::FILE* out = stderr,
              std::chrono::milliseconds delay = std::chrono::milliseconds(500));
  ~ProgressBar() { Finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // RunControl's progress callback: redraws at most ~15 times a second.
  void Update(Phase phase, double fraction);
  // A batch's overall bar: "label [=====>    ] 3/10 files". Same delay and
  // redraw rate; thread-safe callers serialise it themselves.
  void UpdateCount(std::size_t done, std::size_t total);
  // Erases the bar if it was drawn.
  void Finish();
  bool drawn() const { return drawn_; }

  // The bar's text, e.g. "tree.ply [=========>          ]  47% graph".
  static std::string Format(const std::string& label, Phase phase, double fraction, int width);

  // Whether stderr is a terminal.
  static bool StderrIsTerminal();

 private:
  bool enabled_;
  std::string label_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_{};
  std::chrono::milliseconds delay_;
  bool drawn_ = false;
};

}  // namespace ogskel::cli
