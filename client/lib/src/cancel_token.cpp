#include "ogskel/client/cancel_token.h"

#include <algorithm>
#include <utility>

namespace ogskel {

void CancelToken::Cancel() {
  std::vector<std::function<void()>> run;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (cancelled_.exchange(true, std::memory_order_acq_rel)) return;
    for (Entry& e : callbacks_) run.push_back(e.fn);
  }
  // Outside the lock: a callback may finish its call, which unregisters.
  for (auto& fn : run) fn();
}

std::uint64_t CancelToken::Register(std::function<void()> on_cancel) {
  std::uint64_t id;
  {
    std::lock_guard<std::mutex> lock(mu_);
    id = next_id_++;
    if (!cancelled()) {
      callbacks_.push_back({id, std::move(on_cancel)});
      return id;
    }
  }
  on_cancel();
  return id;
}

void CancelToken::Unregister(std::uint64_t id) {
  std::lock_guard<std::mutex> lock(mu_);
  callbacks_.erase(std::remove_if(callbacks_.begin(), callbacks_.end(),
                                  [id](const Entry& e) { return e.id == id; }),
                   callbacks_.end());
}

}  // namespace ogskel
