// tests/support/dns_server.h: a tiny DNS server on 127.0.0.1:0 (UDP) whose
// answer the test changes, for a client that resolves dns://127.0.0.1:PORT/
// NAME:port as a client in a cluster resolves a headless Service: A queries
// get the current addresses (TTL 0), every other query an empty answer.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace ogskel::testing_support {

class DnsServer {
 public:
  DnsServer() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return;
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { Loop(); });
  }
  ~DnsServer() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  DnsServer(const DnsServer&) = delete;
  DnsServer& operator=(const DnsServer&) = delete;

  int port() const { return port_; }

  // SetAddresses sets the IPv4 addresses every name resolves to.
  void SetAddresses(const std::vector<std::string>& ipv4) {
    std::vector<std::uint32_t> a;
    for (const std::string& ip : ipv4) {
      in_addr addr{};
      inet_pton(AF_INET, ip.c_str(), &addr);
      a.push_back(addr.s_addr);  // network order
    }
    std::lock_guard<std::mutex> lock(mu_);
    addresses_ = std::move(a);
  }

  // queries is the number of A queries answered.
  int queries() const { return queries_.load(); }

 private:
  void Loop() {
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;  // wake up now and then to see stop_
      unsigned char q[512];
      sockaddr_in from{};
      socklen_t from_len = sizeof from;
      const ssize_t n =
          ::recvfrom(fd_, q, sizeof q, 0, reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 12) continue;
      // The question: labels up to the root, then QTYPE and QCLASS.
      std::size_t end = 12;
      while (end < static_cast<std::size_t>(n) && q[end] != 0) end += q[end] + 1;
      if (end + 5 > static_cast<std::size_t>(n)) continue;
      const std::size_t question_end = end + 5;
      const int qtype = q[end + 1] << 8 | q[end + 2];
      std::vector<unsigned char> r(q, q + question_end);
      r[2] = 0x84 | (q[2] & 0x01);  // QR, AA, and RD as asked
      r[3] = 0x80;                  // RA, NOERROR
      r[4] = 0, r[5] = 1;           // one question
      r[6] = r[7] = r[8] = r[9] = r[10] = r[11] = 0;
      if (qtype == 1) {
        std::vector<std::uint32_t> addresses;
        {
          std::lock_guard<std::mutex> lock(mu_);
          addresses = addresses_;
        }
        r[7] = static_cast<unsigned char>(addresses.size());
        for (std::uint32_t a : addresses) {
          const unsigned char answer[] = {0xc0, 0x0c, 0, 1, 0, 1, 0, 0, 0, 0, 0, 4};
          r.insert(r.end(), answer, answer + sizeof answer);
          const auto* bytes = reinterpret_cast<const unsigned char*>(&a);
          r.insert(r.end(), bytes, bytes + 4);
        }
        ++queries_;
      }
      ::sendto(fd_, r.data(), r.size(), 0, reinterpret_cast<sockaddr*>(&from), from_len);
    }
  }

  int fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> queries_{0};
  std::mutex mu_;
  std::vector<std::uint32_t> addresses_;
  std::thread thread_;
};

}  // namespace ogskel::testing_support
