// Sweep reports: summary.json, summary.md and a bar chart like the paper's Fig. 5/6.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/trials/sweep.hpp"

namespace clearbag::trials {

namespace fs = std::filesystem;

namespace {

std::vector<TrialOutcome> canonical_order(std::vector<TrialOutcome> v) {
  std::stable_sort(v.begin(), v.end(), [](const TrialOutcome& a, const TrialOutcome& b) {
    return spec_order(a.spec) < spec_order(b.spec);
  });
  return v;
}

std::string percent(double x) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(0) << 100.0 * x << " %";
  return os.str();
}

void write_markdown(const std::string& path, const std::vector<CellSummary>& cells) {
  std::ostringstream md;
  md << "| planner | tips | bag | successes / trials | rate | Wilson 95 % | unstable | failure "
        "modes |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : cells) {
    std::string modes;
    for (const auto& [m, n] : c.failure_modes)
      modes += (modes.empty() ? "" : ", ") + m + " " + std::to_string(n);
    md << "| " << c.planner << " | " << c.tips << " | " << c.bag << " | " << c.successes << " / "
       << c.trials << " | " << percent(c.rate) << " | " << percent(c.ci.low) << " - "
       << percent(c.ci.high) << " | " << c.unstable << " | " << (modes.empty() ? "-" : modes)
       << " |\n";
  }
  write_file_atomically(path, md.str());
}

void draw_chart(const std::string& path, const std::vector<CellSummary>& cells) {
  // Groups on the x axis are (tips, bag); one bar per planner in each group.
  std::vector<std::string> planners, groups;
  for (const auto& c : cells) {
    if (std::find(planners.begin(), planners.end(), c.planner) == planners.end())
      planners.push_back(c.planner);
    const std::string g = c.tips + ", " + c.bag;
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  // Each bar is at least as wide as its count label ("190/200"), so neighbouring labels never
  // touch.
  const double label_scale = 0.35;
  auto count_label = [](const CellSummary& c) {
    return std::to_string(c.successes) + "/" + std::to_string(c.trials);
  };
  int label_w = 0;
  for (const auto& c : cells) {
    int baseline = 0;
    label_w = std::max(
        label_w,
        cv::getTextSize(count_label(c), cv::FONT_HERSHEY_SIMPLEX, label_scale, 1, &baseline).width);
  }
  const int bar_w = std::max(36, label_w + 8), gap = 30, left = 70, top = 50, plot_h = 300;
  const int group_w = std::max(120, static_cast<int>(planners.size()) * bar_w + gap);
  const int width = std::max(480, left + static_cast<int>(groups.size()) * group_w + 40);
  const int height = top + plot_h + 120;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar palette[] = {
      {180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148}};
  auto y_of = [&](double rate) { return top + static_cast<int>((1.0 - rate) * plot_h); };
  for (int k = 0; k <= 4; ++k) {
    const double r = k / 4.0;
    cv::line(img, {left, y_of(r)}, {width - 20, y_of(r)}, cv::Scalar(225, 225, 225), 1);
    cv::putText(img, std::to_string(k * 25) + "%", {left - 48, y_of(r) + 5},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  cv::putText(img, "grasp success rate, Wilson 95% interval", {left - 50, 28},
              cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const int x0 = left + 15 + static_cast<int>(gi) * group_w;
    for (std::size_t pi = 0; pi < planners.size(); ++pi) {
      for (const auto& c : cells) {
        if (c.planner != planners[pi] || c.tips + ", " + c.bag != groups[gi]) continue;
        const int x = x0 + static_cast<int>(pi) * bar_w;
        cv::rectangle(img, {x, y_of(c.rate)}, {x + bar_w - 6, y_of(0)}, palette[pi % 5],
                      cv::FILLED);
        const int xm = x + (bar_w - 6) / 2;
        cv::line(img, {xm, y_of(c.ci.low)}, {xm, y_of(c.ci.high)}, cv::Scalar(0, 0, 0), 1);
        cv::line(img, {xm - 5, y_of(c.ci.low)}, {xm + 5, y_of(c.ci.low)}, cv::Scalar(0, 0, 0), 1);
        cv::line(img, {xm - 5, y_of(c.ci.high)}, {xm + 5, y_of(c.ci.high)}, cv::Scalar(0, 0, 0), 1);
        int baseline = 0;
        const std::string label = count_label(c);
        const int w =
            cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, label_scale, 1, &baseline).width;
        cv::putText(img, label, {xm - w / 2, y_of(0) + 16}, cv::FONT_HERSHEY_SIMPLEX, label_scale,
                    cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      }
    }
    const auto comma = groups[gi].find(", ");
    cv::putText(img, groups[gi].substr(0, comma), {x0, y_of(0) + 36}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, groups[gi].substr(comma + 2), {x0, y_of(0) + 54}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  for (std::size_t pi = 0; pi < planners.size(); ++pi) {
    const int y = height - 40 + static_cast<int>(pi % 2) * 18,
              x = left + static_cast<int>(pi / 2) * 200;
    cv::rectangle(img, {x, y - 10}, {x + 12, y + 2}, palette[pi % 5], cv::FILLED);
    cv::putText(img, planners[pi], {x + 18, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
  }
  cv::line(img, {left, y_of(0)}, {width - 20, y_of(0)}, cv::Scalar(0, 0, 0), 1);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) throw InputError(path + ": cannot encode the chart");
  write_file_atomically(path,
                        std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace

void write_reports(const std::string& dir, const std::vector<TrialOutcome>& outcomes) {
  fs::create_directories(dir);
  const auto cells = summarize(canonical_order(outcomes));
  nlohmann::json j = nlohmann::json::array();
  for (const auto& c : cells) j.push_back(to_json(c));
  // Each file whole or not at all (a kill while reporting leaves the previous version); the chart
  // and table first, summary.json last, so a summary.json newer than trials.jsonl means all three
  // are.
  write_markdown((fs::path(dir) / "summary.md").string(), cells);
  if (!cells.empty()) draw_chart((fs::path(dir) / "chart.png").string(), cells);
  write_file_atomically((fs::path(dir) / "summary.json").string(), j.dump(2) + "\n");
}

}  // namespace clearbag::trials
