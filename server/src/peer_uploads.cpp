#include "peer_uploads.h"

#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace ogskel::server {

std::string PeerHost(std::string_view peer) {
  for (std::string_view scheme : {std::string_view("ipv4:"), std::string_view("ipv6:")}) {
    if (peer.substr(0, scheme.size()) != scheme) continue;
    std::string_view rest = peer.substr(scheme.size());
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string_view::npos) return std::string(rest);
    return std::string(rest.substr(0, colon));
  }
  return std::string(peer);
}

PeerUploads::Slot& PeerUploads::Slot::operator=(Slot&& other) noexcept {
  if (this != &other) {
    Release();
    owner_ = other.owner_;
    host_ = std::move(other.host_);
    other.owner_ = nullptr;
  }
  return *this;
}

void PeerUploads::Slot::Release() {
  if (owner_ == nullptr) return;
  owner_->Give(host_);
  owner_ = nullptr;
}

absl::StatusOr<PeerUploads::Slot> PeerUploads::Acquire(std::string_view peer) {
  std::string host = PeerHost(peer);
  if (limit_ <= 0) return Slot();
  std::lock_guard<std::mutex> lock(mu_);
  int& n = uploads_[host];
  if (n >= limit_) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "too many uploads from ", host, ": ", n, " are in progress (--max-uploads-per-peer=",
        limit_, "); retry when one has ended"));
  }
  ++n;
  return Slot(this, std::move(host));
}

void PeerUploads::Give(const std::string& host) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = uploads_.find(host);
  if (it == uploads_.end()) return;
  if (--it->second <= 0) uploads_.erase(it);
}

int PeerUploads::in_progress(std::string_view peer) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = uploads_.find(PeerHost(peer));
  return it == uploads_.end() ? 0 : it->second;
}

}  // namespace ogskel::server
