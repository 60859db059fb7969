// tests/support/gate.h: a stand-in for the server's computation that can hold
// workers, shared by the server and client tests.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "gtest/gtest.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/server/options.h"

namespace ogskel::testing_support {

// Gate makes the server's computation block for the next `block` jobs until
// released or cancelled, so tests can hold a worker deterministically; it
// counts the jobs it saw.
struct Gate {
  std::mutex mu;
  std::condition_variable cv;
  int block = 0;
  int started = 0;
  int jobs = 0;
  bool released = false;

  server::SkeletonizeFn Fn() {
    return [this](PointCloudView cloud, const SkeletonizeOptions& options,
                  RunControl* control) -> absl::StatusOr<Skeleton> {
      std::unique_lock<std::mutex> lock(mu);
      ++jobs;
      if (block > 0) {
        --block;
        ++started;
        cv.notify_all();
        // RunControl has no notification: poll its flag as the core does.
        while (!released && !control->cancelled()) {
          cv.wait_for(lock, std::chrono::milliseconds(2));
        }
        if (!released) return absl::CancelledError("cancelled");
      }
      lock.unlock();
      return skeletonize(cloud, options, control);
    };
  }
  void WaitStarted(int n) {
    std::unique_lock<std::mutex> lock(mu);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(60), [&] { return started >= n; }));
  }
  void Release() {
    std::lock_guard<std::mutex> lock(mu);
    released = true;
    cv.notify_all();
  }
  int Jobs() {
    std::lock_guard<std::mutex> lock(mu);
    return jobs;
  }
};

}  // namespace ogskel::testing_support
