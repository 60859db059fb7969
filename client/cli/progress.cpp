#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace ogskel::cli {

constexpr int kPhases = static_cast<int>(Phase::kRefine) + 1;

ProgressBar::ProgressBar(bool enabled, std::string label, std::FILE* out,
                         std::chrono::milliseconds delay)
    : enabled_(enabled),
      label_(std::move(label)),
      out_(out),
      start_(std::chrono::steady_clock::now()),
      delay_(delay) {}

bool ProgressBar::StderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

std::string ProgressBar::Format(const std::string& label, Phase phase, double fraction,
                                int width) {
  fraction = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  const double overall = (static_cast<int>(phase) + fraction) / kPhases;
  const int filled = static_cast<int>(overall * width);
  std::string bar(width, ' ');
  for (int i = 0; i < filled && i < width; ++i) bar[i] = '=';
  if (filled < width) bar[filled] = '>';
  const int percent = static_cast<int>(overall * 100);
  return absl::StrCat(label, " [", bar, "] ", percent < 10 ? "  " : percent < 100 ? " " : "",
                      percent, "% ", std::string(PhaseName(phase)));
}

void ProgressBar::Update(Phase phase, double fraction) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < delay_) return;
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(66)) return;
  last_draw_ = now;
  drawn_ = true;
  const std::string text = Format(label_, phase, fraction, 30);
  std::fprintf(out_, "\r%s\033[K", text.c_str());
  std::fflush(out_);
}

void ProgressBar::UpdateCount(std::size_t done, std::size_t total) {
  if (!enabled_ || total == 0) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < delay_) return;
  if (drawn_ && done < total && now - last_draw_ < std::chrono::milliseconds(66)) return;
  last_draw_ = now;
  drawn_ = true;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(static_cast<double>(done) / static_cast<double>(total) * kWidth);
  std::string bar(kWidth, ' ');
  for (int i = 0; i < filled && i < kWidth; ++i) bar[i] = '=';
  if (filled < kWidth) bar[filled] = '>';
  const std::string text = absl::StrCat(label_, " [", bar, "] ", done, "/", total, " files");
  std::fprintf(out_, "\r%s\033[K", text.c_str());
  std::fflush(out_);
}

void ProgressBar::Finish() {
  if (!drawn_) return;
  std::fprintf(out_, "\r\033[K");
  std::fflush(out_);
  drawn_ = false;
  enabled_ = false;
}

}  // namespace ogskel::cli
