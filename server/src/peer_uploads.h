// peer_uploads.h: how many uploads each peer (client address) has in
// progress, against --max-uploads-per-peer, so that one client cannot hold
// every call slot and the memory budget with uploads it never finishes. No
// gRPC here: peers are gRPC's peer strings ("ipv4:10.0.0.5:41234").
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"

namespace ogskel::server {

// PeerHost is the address of a gRPC peer without its port: "ipv4:1.2.3.4:5"
// -> "1.2.3.4", "ipv6:[::1]:5" -> "[::1]"; other forms (unix:...) whole.
std::string PeerHost(std::string_view peer);

class PeerUploads {
 public:
  // limit 0 = no limit.
  explicit PeerUploads(int limit) : limit_(limit) {}

  // Slot is one upload in progress; given back when destroyed or
  // Release()d. Movable.
  class Slot {
   public:
    Slot() = default;
    ~Slot() { Release(); }
    Slot(Slot&& other) noexcept : owner_(other.owner_), host_(std::move(other.host_)) {
      other.owner_ = nullptr;
    }
    Slot& operator=(Slot&& other) noexcept;
    void Release();

   private:
    friend class PeerUploads;
    Slot(PeerUploads* owner, std::string host) : owner_(owner), host_(std::move(host)) {}
    PeerUploads* owner_ = nullptr;
    std::string host_;
  };

  // Acquire takes a slot for `peer`'s host; ResourceExhausted naming the
  // limit and the host when it has `limit` uploads in progress already.
  absl::StatusOr<Slot> Acquire(std::string_view peer);

  // in_progress is the number of uploads of `peer`'s host (for tests).
  int in_progress(std::string_view peer) const;

 private:
  void Give(const std::string& host);

  const int limit_;
  mutable std::mutex mu_;
  std::map<std::string, int, std::less<>> uploads_ ABSL_GUARDED_BY(mu_);
};

}  // namespace ogskel::server
