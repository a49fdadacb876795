#pragma once
/// A one-line progress bar on stderr for long commands (training, sweeps, data sets).
/// Redraws at most ten times a second; prints plain lines instead when stderr is not a terminal.

#include <chrono>
#include <cstddef>
#include <string>

namespace clearbag {

/// A progress bar for one long command: update() as the work advances, finish() at the end.
class ProgressBar {
 public:
  /// total: number of steps; label: shown before the bar.
  ProgressBar(std::size_t total, std::string label);
  /// Sets the number of finished steps and an optional status text (e.g. "loss 0.31").
  void update(std::size_t done, const std::string& status = "");
  /// Draws the final state and ends the line.
  void finish(const std::string& status = "");

 private:
  void draw(const std::string& status, bool final);
  std::size_t total_, done_ = 0;
  std::string label_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::size_t last_plain_decile_ = 0;
};

}  // namespace clearbag
