#include "bench/load/workload.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "proto/base64.h"

namespace iom::load {
namespace {

// A cluttered tabletop of one object: coloured shapes and text on a
// noisy background, all drawn from `seed`; `view` shifts and re-lights it
// the way an approach from another pose would.
cv::Mat Scene(int seed, int view, int width, int height) {
  cv::RNG rng(static_cast<uint64_t>(seed) * 7919u + 17u);
  cv::Mat base(height + 80, width + 80, CV_8UC3);
  rng.fill(base, cv::RNG::UNIFORM, cv::Scalar::all(30), cv::Scalar::all(90));
  cv::GaussianBlur(base, base, cv::Size(5, 5), 0);
  for (int i = 0; i < 40; ++i) {
    const cv::Scalar colour(rng.uniform(0, 255), rng.uniform(0, 255),
                            rng.uniform(0, 255));
    const cv::Point a(rng.uniform(0, base.cols), rng.uniform(0, base.rows));
    const cv::Point b(rng.uniform(0, base.cols), rng.uniform(0, base.rows));
    switch (i % 4) {
      case 0:
        cv::rectangle(base, a, b, colour, cv::FILLED);
        break;
      case 1:
        cv::circle(base, a, rng.uniform(5, 60), colour, cv::FILLED);
        break;
      case 2:
        cv::line(base, a, b, colour, rng.uniform(1, 6));
        break;
      default:
        cv::putText(base, "obj" + std::to_string(seed), a,
                    cv::FONT_HERSHEY_SIMPLEX, rng.uniform(0.5, 2.0), colour, 2);
        break;
    }
  }
  const int dx = 10 * (view % 5), dy = 8 * (view % 4);
  cv::Mat frame = base(cv::Rect(dx, dy, width, height)).clone();
  frame.convertTo(frame, -1, 1.0, 6.0 * (view % 3) - 6.0);
  return frame;
}

}  // namespace

Workload::Workload(const WorkloadConfig& config) : config_(config) {
  size_t total = 0;
  for (int k = 0; k < config.objects; ++k) {
    std::vector<std::string> views;
    for (int v = 0; v < config.views; ++v) {
      std::vector<uchar> jpeg;
      cv::imencode(".jpg", Scene(k, v, config.width, config.height), jpeg,
                   {cv::IMWRITE_JPEG_QUALITY, 85});
      total += jpeg.size();
      views.push_back(Base64Encode(std::string_view(
          reinterpret_cast<const char*>(jpeg.data()), jpeg.size())));
    }
    b64_.push_back(std::move(views));
  }
  frame_bytes_ = total / static_cast<size_t>(config.objects * config.views);
}

std::string Workload::Ops(int k) const {
  // Half the objects are latched microwaves: the rule distiller stores
  // release-latch, open-door for them.
  return k % 2 == 0 ? R"([{"op":"open-door","outcome":"succeeded"}])"
                    : R"([{"op":"open-door","outcome":"failed"},)"
                      R"({"op":"release-latch","outcome":"succeeded"},)"
                      R"({"op":"open-door","outcome":"succeeded"}])";
}

std::string Workload::RegisterBody(int k) const {
  return R"({"task":"microwave","robot_id":"load-setup","first_frame":")" +
         b64_[k][0] + R"(","operations":)" + Ops(k) + R"(,"success":true})";
}

std::string Workload::RecallBody(int k, int view,
                                 const std::string& robot) const {
  return R"({"task":"microwave","robot_id":")" + robot + R"(","image":")" +
         b64_[k][view % config_.views] + R"("})";
}

std::string Workload::EncounterBody(int k, int view, const std::string& key,
                                    const std::string& robot) const {
  std::string body = R"({"task":"microwave","robot_id":")" + robot +
                     R"(","idempotency_key":")" + key + R"(","first_frame":")" +
                     b64_[k][view % config_.views] + R"(","frames":[)";
  for (int i = 1; i < config_.frames; ++i) {
    if (i > 1) body += ",";
    body += "\"" + b64_[k][(view + i) % config_.views] + "\"";
  }
  return body + R"(],"operations":)" + Ops(k) + R"(,"success":true})";
}

}  // namespace iom::load
