#include "clearbag/core/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace clearbag {

ProgressBar::ProgressBar(std::size_t total, std::string label)
    : total_(total == 0 ? 1 : total),
      label_(std::move(label)),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

void ProgressBar::update(std::size_t done, const std::string& status) {
  done_ = done > total_ ? total_ : done;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    draw(status, false);
  } else {
    // Without a terminal: one line per tenth, so logs stay short.
    const std::size_t decile = done_ * 10 / total_;
    if (decile > last_plain_decile_) {
      last_plain_decile_ = decile;
      draw(status, false);
    }
  }
}

void ProgressBar::finish(const std::string& status) { draw(status, true); }

void ProgressBar::draw(const std::string& status, bool final) {
  constexpr int kWidth = 30;
  const double frac = static_cast<double>(done_) / total_;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = frac > 0 ? elapsed * (1 - frac) / frac : 0.0;
  char bar[kWidth + 1];
  const int filled = static_cast<int>(frac * kWidth);
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
  bar[kWidth] = '\0';
  std::fprintf(stderr, "%s%s [%s] %zu/%zu %.0fs%s%s%s", tty_ ? "\r" : "", label_.c_str(), bar,
               done_, total_, final ? elapsed : eta, final ? "" : " left",
               status.empty() ? "" : "  ", status.c_str());
  if (final || !tty_) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace clearbag
