#include "tests/integration/views_fixture.h"

#include <chrono>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

namespace iom::testing {

using json = nlohmann::json;

std::string Coil(const std::string& name) {
  const std::string path =
      std::string(IOM_SOURCE_DIR) + "/tests/data/coil/" + name + ".png";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("missing test image " + path);
  return std::string((std::istreambuf_iterator<char>(in)),
                     std::istreambuf_iterator<char>());
}

std::string CoilInClutter(const std::string& name, int x, int y) {
  const std::string scene = SceneJpeg(97, 0);
  cv::Mat frame = cv::imdecode(
      cv::Mat(1, static_cast<int>(scene.size()), CV_8U,
              const_cast<char*>(scene.data())),
      cv::IMREAD_COLOR);
  const std::string png = Coil(name);
  cv::Mat object =
      cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8U,
                           const_cast<char*>(png.data())),
                   cv::IMREAD_COLOR);
  object.copyTo(frame(cv::Rect(x, y, object.cols, object.rows)));
  std::vector<uchar> out;
  cv::imencode(".jpg", frame, out, {cv::IMWRITE_JPEG_QUALITY, 92});
  return std::string(out.begin(), out.end());
}

std::string MaskPng(int width, int height, int x, int y, int w, int h) {
  cv::Mat mask(height, width, CV_8U, cv::Scalar(0));
  mask(cv::Rect(x, y, w, h)).setTo(255);
  std::vector<uchar> out;
  cv::imencode(".png", mask, out);
  return std::string(out.begin(), out.end());
}

json ViewsTest::Encounter(const std::string& first,
                          const std::vector<std::string>& frames,
                          const std::string& key) const {
  json images = json::array();
  for (const std::string& f : frames) images.push_back(Image(f));
  return {{"task", "microwave"},
          {"idempotency_key", key},
          {"first_frame", Image(first)},
          {"frames", images},
          {"operations", Ops({{"open-door", "failed"},
                              {"release-latch", "succeeded"},
                              {"open-door", "succeeded"}})},
          {"success", true}};
}

void ViewsTest::RegisterGallery() {
  for (const char* other : {"obj1__0", "obj5__0", "obj7__0", "obj10__0"}) {
    Reply r = Post("/v1/encounters", Encounter(Coil(other), {}, other));
    ASSERT_EQ(r.status, 201) << r.raw;
  }
}

int ViewsTest::WaitForKeyViews(int64_t encounter_id, int64_t instance_id) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(1);
  while (std::chrono::steady_clock::now() < deadline) {
    Reply enc = Send("GET", "/v1/encounters/" + std::to_string(encounter_id));
    const json& job = enc.body.is_object() ? enc.body["key_view_job"] : json();
    const bool finished =
        enc.status == 200 &&
        (job.is_null() || job["state"] == "done" || job["state"] == "failed");
    if (finished) {
      Reply inst = Send("GET", "/v1/instances/" + std::to_string(instance_id));
      return inst.status == 200 ? inst.body["key_views"].get<int>() : 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

ViewsTest::Reply ViewsTest::RecallJpegs(const std::vector<std::string>& images) {
  json body = {{"task", "microwave"}, {"image", Image(images.front())}};
  for (size_t i = 1; i < images.size(); ++i) {
    body["images"].push_back(Image(images[i]));
  }
  return Post("/v1/recall", body);
}

}  // namespace iom::testing
