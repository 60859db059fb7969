#include "common.h"

#include "ogskel/formats/file_io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <utility>

namespace ogskel::io::internal {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

absl::Status ErrnoStatus(int err, const std::string& path, std::string_view what) {
  std::string msg = Cat(path, ": ", what, ": ", std::strerror(err));
  switch (err) {
    case ENOENT:
    case ENOTDIR:
      return absl::NotFoundError(msg);
    case EACCES:
    case EPERM:
      return absl::PermissionDeniedError(msg);
    default:
      return absl::UnavailableError(msg);
  }
}

// "-" is standard input (a pipe is read, a redirected file mapped).
const char* OsPath(const std::string& path) { return path == "-" ? "/dev/stdin" : path.c_str(); }

}  // namespace

absl::StatusOr<std::string> ReadFileBytes(const std::string& path) {
  FilePtr f(std::fopen(OsPath(path), "rb"));
  if (!f) return ErrnoStatus(errno, path, "cannot open");
  struct stat st;
  if (fstat(fileno(f.get()), &st) != 0) return ErrnoStatus(errno, path, "cannot stat");
  if (S_ISDIR(st.st_mode)) return absl::InvalidArgumentError(Cat(path, ": is a directory"));
  std::string bytes;
  if (S_ISREG(st.st_mode)) {
    // One read of the whole file.
    bytes.resize(static_cast<std::size_t>(st.st_size));
    std::size_t got = bytes.empty() ? 0 : std::fread(bytes.data(), 1, bytes.size(), f.get());
    if (got != bytes.size()) {
      if (std::ferror(f.get())) return ErrnoStatus(errno, path, "read error");
      bytes.resize(got);  // the file shrank while reading
    }
    // The file may have grown; pick up the rest.
  }
  char buf[1 << 16];
  for (;;) {
    std::size_t got = std::fread(buf, 1, sizeof(buf), f.get());
    bytes.append(buf, got);
    if (got < sizeof(buf)) {
      if (std::ferror(f.get())) return ErrnoStatus(errno, path, "read error");
      break;
    }
  }
  return bytes;
}

FileBytes& FileBytes::operator=(FileBytes&& other) noexcept {
  if (this != &other) {
    if (map_) munmap(const_cast<char*>(map_), map_size_);
    map_ = std::exchange(other.map_, nullptr);
    map_size_ = std::exchange(other.map_size_, 0);
    data_ = std::move(other.data_);
  }
  return *this;
}

FileBytes::~FileBytes() {
  if (map_) munmap(const_cast<char*>(map_), map_size_);
}

absl::StatusOr<FileBytes> FileBytes::Open(const std::string& path) {
  FileBytes out;
  int fd = open(OsPath(path), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    struct stat st;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      std::size_t size = static_cast<std::size_t>(st.st_size);
      // Populated up front (no page-by-page faults: a 1M-point PLY in a few
      // ms) only up to 256 MiB: a larger file may be refused from its header
      // (the point limit), and a sparse one claiming 2 GB of points must not
      // cost 2 GB of page cache before that. Beyond it pages come on demand.
      constexpr std::size_t kPopulateLimit = std::size_t{256} << 20;
      const int flags = MAP_PRIVATE | (size <= kPopulateLimit ? MAP_POPULATE : 0);
      void* m = mmap(nullptr, size, PROT_READ, flags, fd, 0);
      if (m != MAP_FAILED && size > kPopulateLimit) madvise(m, size, MADV_SEQUENTIAL);
      if (m != MAP_FAILED) {
        close(fd);
        out.map_ = static_cast<const char*>(m);
        out.map_size_ = size;
        return out;
      }
    }
    close(fd);
  }
  // Fall back to reading (and let it produce the error for missing files).
  absl::StatusOr<std::string> bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  out.data_ = std::move(*bytes);
  return out;
}

void ReserveFloats(std::vector<float>* v, std::size_t n) {
  v->reserve(n);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  if (n * sizeof(float) >= 2 * kHuge && v->empty()) {
    std::uintptr_t begin = reinterpret_cast<std::uintptr_t>(v->data());
    std::uintptr_t end = begin + n * sizeof(float);
    std::uintptr_t b = (begin + kHuge - 1) & ~(kHuge - 1);
    std::uintptr_t e = end & ~(kHuge - 1);
    if (e > b) madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);  // a hint only
  }
#endif
}

absl::Status WriteFileBytes(const std::string& path, std::string_view bytes) {
  return WriteFileAtomically(path, bytes);
}

std::string Extension(std::string_view path) {
  std::size_t slash = path.find_last_of('/');
  std::string_view base = slash == std::string_view::npos ? path : path.substr(slash + 1);
  std::size_t dot = base.find_last_of('.');
  if (dot == std::string_view::npos || dot == 0) return "";
  std::string ext(base.substr(dot + 1));
  for (char& c : ext) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return ext;
}

std::string_view NextLine(std::string_view& rest) {
  std::size_t nl = rest.find('\n');
  std::string_view line;
  if (nl == std::string_view::npos) {
    line = rest;
    rest = {};
  } else {
    line = rest.substr(0, nl);
    rest.remove_prefix(nl + 1);
  }
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

std::string_view StripSpace(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    std::size_t start = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

bool ParseU64(std::string_view s, std::uint64_t* v) {
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool ParseI64(std::string_view s, std::int64_t* v) {
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && ptr == s.data() + s.size();
}

namespace {
template <typename T>
bool ParseReal(std::string_view s, T* v) {
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && s.front() == '-') return false;
  }
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  if (ptr != s.data() + s.size()) return false;
  if (ec == std::errc()) return true;
  if (ec == std::errc::result_out_of_range) {
    // Keep overflow as +-inf and underflow as a signed zero, like strtod.
    double d = std::strtod(std::string(s).c_str(), nullptr);
    if constexpr (sizeof(T) == 4) {
      *v = NarrowToFloat(d);
    } else {
      *v = d;
    }
    return true;
  }
  return false;
}
}  // namespace

bool ParseFloat(std::string_view s, float* v) { return ParseReal(s, v); }
bool ParseDouble(std::string_view s, double* v) { return ParseReal(s, v); }

void AppendFloat(std::string* out, float v) {
  if (std::isnan(v)) return out->append("nan"), void();
  if (std::isinf(v)) return out->append(v > 0 ? "inf" : "-inf"), void();
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, ptr);
}

void AppendDouble(std::string* out, double v) {
  if (std::isnan(v)) return out->append("nan"), void();
  if (std::isinf(v)) return out->append(v > 0 ? "inf" : "-inf"), void();
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, ptr);
}

void AppendInt(std::string* out, std::int64_t v) {
  char buf[24];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, ptr);
}

std::string Quote(std::string_view token) {
  std::string out = "\"";
  std::size_t n = 0;
  for (char c : token) {
    if (++n > 40) {
      out += "...";
      break;
    }
    unsigned char u = static_cast<unsigned char>(c);
    if (u < 32 || u >= 127 || c == '"' || c == '\\') {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  out += "\"";
  return out;
}

}  // namespace ogskel::io::internal

namespace ogskel::io {
namespace {

// WriteAll writes every byte to `fd`; errno is set on failure.
bool WriteAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

}  // namespace

absl::Status WriteFileAtomically(const std::string& path, std::string_view bytes) {
  if (path == "-") {
    if (!WriteAll(STDOUT_FILENO, bytes)) return internal::ErrnoStatus(errno, "standard output", "write error");
    return absl::OkStatus();
  }
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (base.empty()) return internal::ErrnoStatus(EISDIR, path, "cannot create");
  // A unique name next to the target, so the rename stays on one file
  // system; O_EXCL never reuses someone else's file. 0666 lets the umask
  // decide the mode, as a plain fopen would.
  static std::atomic<unsigned> counter{0};
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = internal::Cat(dir, ".", base, ".", ::getpid(), "-", counter.fetch_add(1), ".tmp");
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) return internal::ErrnoStatus(errno, path, "cannot create");
  const bool written = WriteAll(fd, bytes);
  const int write_errno = errno;
  if (::close(fd) != 0 || !written) {
    const int err = written ? errno : write_errno;
    ::unlink(tmp.c_str());
    return internal::ErrnoStatus(err, path, "write error (the old file, if any, is unchanged)");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return internal::ErrnoStatus(err, path, "cannot replace");
  }
  return absl::OkStatus();
}

}  // namespace ogskel::io
