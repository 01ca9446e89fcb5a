// The report's PNG: one panel per task, ops per successful episode by
// encounter index (the first explores; later ones should not), one curve
// per variant, and the panel's numbers.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robot/sim/report.h"

namespace iom::sim {
namespace {

const std::vector<std::pair<std::string, cv::Scalar>> kVariants = {
    {"Random", cv::Scalar(60, 60, 220)},
    {"GT", cv::Scalar(60, 160, 60)},
    {"IOM", cv::Scalar(200, 110, 30)}};

void Text(cv::Mat& img, const std::string& s, cv::Point at, double size = 0.45,
          cv::Scalar color = cv::Scalar(30, 30, 30)) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size, color, 1,
              cv::LINE_AA);
}

void Panel(cv::Mat& img, const TaskReport& t, cv::Rect box) {
  cv::rectangle(img, box, cv::Scalar(180, 180, 180));
  Text(img, t.task, {box.x + 8, box.y + 20}, 0.6);
  const cv::Rect plot(box.x + 45, box.y + 35, box.width - 60, box.height - 145);
  double max_ops = 1;
  size_t n = 0;
  for (const auto& [name, s] : t.variants) {
    for (size_t i = 0; i < s.ops_by_index_n.size(); ++i) {
      if (s.ops_by_index_n[i]) {
        max_ops = std::max(max_ops, s.ops_by_index_sum[i] / s.ops_by_index_n[i]);
      }
    }
    n = std::max(n, s.ops_by_index_n.size());
  }
  max_ops = std::ceil(max_ops + 0.5);
  cv::line(img, plot.tl(), {plot.x, plot.br().y}, cv::Scalar(0, 0, 0));
  cv::line(img, {plot.x, plot.br().y}, plot.br(), cv::Scalar(0, 0, 0));
  for (int v = 0; v <= static_cast<int>(max_ops); ++v) {
    const int y = plot.br().y - static_cast<int>(plot.height * v / max_ops);
    Text(img, std::to_string(v), {plot.x - 18, y + 4}, 0.4);
  }
  auto point = [&](size_t i, double ops) {
    const double x = n > 1 ? static_cast<double>(i) / (n - 1) : 0.5;
    return cv::Point(plot.x + static_cast<int>(x * plot.width),
                     plot.br().y - static_cast<int>(plot.height * ops / max_ops));
  };
  for (size_t i = 0; i < n; ++i) {
    Text(img, "#" + std::to_string(i + 1), point(i, 0) + cv::Point(-8, 16), 0.4);
  }
  int row = 0;
  for (const auto& [name, color] : kVariants) {
    auto it = t.variants.find(name);
    if (it == t.variants.end()) continue;
    const VariantStats& s = it->second;
    std::optional<cv::Point> last;
    for (size_t i = 0; i < s.ops_by_index_n.size(); ++i) {
      if (!s.ops_by_index_n[i]) continue;
      const cv::Point p = point(i, s.ops_by_index_sum[i] / s.ops_by_index_n[i]);
      cv::circle(img, p, 4, color, -1, cv::LINE_AA);
      if (last) cv::line(img, *last, p, color, 2, cv::LINE_AA);
      last = p;
    }
    char label[96];
    std::snprintf(label, sizeof(label), "%-6s ops %.2f  success %.2f",
                  name.c_str(), s.RepeatOps(), s.RepeatSuccess());
    Text(img, label, {box.x + 10, box.br().y - 84 + 16 * row}, 0.42, color);
    ++row;
    if (name == "IOM" && s.recognition.true_hits + s.recognition.misses > 0) {
      const RecognitionTally& rec = s.recognition;
      Text(img,
           "recognition: " + std::to_string(rec.true_hits) + " hits, " +
               std::to_string(rec.misses) + " misses, " +
               std::to_string(rec.false_hits) + " false hits",
           {box.x + 10, box.br().y - 20}, 0.42);
    }
  }
  if (std::optional<double> r = t.Recovery()) {
    Text(img, "IOM recovers " + std::to_string(static_cast<int>(100 * *r + 0.5)) +
                  "% of the GT saving",
         {box.x + 10, box.br().y - 4}, 0.42);
  }
}

}  // namespace

Status WritePlot(const std::vector<TaskReport>& tasks, const std::string& path) {
  const int cols = std::min<int>(4, static_cast<int>(tasks.size()));
  const int rows = (static_cast<int>(tasks.size()) + cols - 1) / std::max(cols, 1);
  const int w = 330, h = 300;
  cv::Mat img(std::max(rows, 1) * h + 30, std::max(cols, 1) * w,
              CV_8UC3, cv::Scalar(255, 255, 255));
  Text(img, "ops per successful episode by encounter index (repeat-encounter "
            "figures below each panel)", {10, 20}, 0.5);
  for (size_t i = 0; i < tasks.size(); ++i) {
    const int c = static_cast<int>(i) % cols, r = static_cast<int>(i) / cols;
    Panel(img, tasks[i], cv::Rect(c * w + 5, 30 + r * h, w - 10, h - 10));
  }
  try {
    if (!cv::imwrite(path, img)) return Internal("cannot write " + path);
  } catch (const cv::Exception& e) {
    return Internal(std::string("plot: ") + e.what());
  }
  return Status::Ok();
}

}  // namespace iom::sim
