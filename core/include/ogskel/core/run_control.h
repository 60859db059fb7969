// ogskel/core/run_control.h: cancellation and progress for long runs.
#pragma once

#include <atomic>
#include <functional>
#include <string_view>

namespace ogskel {

// The phases of one skeletonize() run, in order.
enum class Phase {
  kValidate = 0,
  kOctree,
  kGraph,
  kReduce,
  kRefine,  // beyond the paper: axis re-centring, clean-up, radii, labels
};

// PhaseName returns a short lower-case name ("octree", "graph", ...).
std::string_view PhaseName(Phase phase);

// RunControl is shared between the caller and a running skeletonize() call.
// Cancel() may be called from any thread at any time; the run checks the flag
// in every long loop (at least every few milliseconds of work) and then returns
// absl::CancelledError. The progress callback, if set, is called from the
// running thread with monotonically non-decreasing fractions per phase; it must
// be cheap and must not call back into the core.
class RunControl {
 public:
  using ProgressFn = std::function<void(Phase phase, double fraction)>;

  RunControl() = default;
  explicit RunControl(ProgressFn progress) : progress_(std::move(progress)) {}
  RunControl(const RunControl&) = delete;
  RunControl& operator=(const RunControl&) = delete;

  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

  void set_progress(ProgressFn progress) { progress_ = std::move(progress); }
  void Report(Phase phase, double fraction) const {
    if (progress_) progress_(phase, fraction);
  }

 private:
  std::atomic<bool> cancelled_{false};
  ProgressFn progress_;
};

}  // namespace ogskel
