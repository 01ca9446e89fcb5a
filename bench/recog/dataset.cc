#include "bench/recog/dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>

namespace iom::recog::bench {
namespace {

// cv::RNG's first outputs are nearly linear in a small seed; scramble it
// (splitmix64) so scenes from neighbouring seeds are unrelated.
uint64_t Mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

cv::Scalar RandomColour(cv::RNG& rng) {
  return cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256),
                    rng.uniform(0, 256));
}

std::string RandomText(cv::RNG& rng) {
  static const char kChars[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  std::string s;
  const int n = rng.uniform(3, 10);
  for (int i = 0; i < n; ++i) s += kChars[rng.uniform(0, 62)];
  return s;
}

void DrawShape(cv::Mat& img, cv::RNG& rng) {
  const cv::Point p(rng.uniform(0, img.cols), rng.uniform(0, img.rows));
  const int r = rng.uniform(8, img.cols / 5);
  const int thick = rng.uniform(0, 3) == 0 ? rng.uniform(1, 5) : cv::FILLED;
  switch (rng.uniform(0, 5)) {
    case 0:
      cv::circle(img, p, r, RandomColour(rng), thick, cv::LINE_AA);
      break;
    case 1:
      cv::rectangle(img, p, p + cv::Point(r, rng.uniform(8, r + 9)),
                    RandomColour(rng), thick);
      break;
    case 2:
      cv::line(img, p,
               cv::Point(rng.uniform(0, img.cols), rng.uniform(0, img.rows)),
               RandomColour(rng), rng.uniform(1, 6), cv::LINE_AA);
      break;
    case 3: {
      std::vector<cv::Point> poly;
      for (int i = 0; i < rng.uniform(3, 7); ++i) {
        poly.push_back(p + cv::Point(rng.uniform(-r, r), rng.uniform(-r, r)));
      }
      cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly},
                   RandomColour(rng), cv::LINE_AA);
      break;
    }
    default:
      cv::putText(img, RandomText(rng), p, rng.uniform(0, 8),
                  rng.uniform(0.4, 1.2), RandomColour(rng), rng.uniform(1, 3),
                  cv::LINE_AA);
  }
}

// A textured patch: stripes or checks with noise, as on fabric or shelves.
void DrawTexture(cv::Mat& img, cv::RNG& rng) {
  const int w = rng.uniform(40, img.cols / 2),
            h = rng.uniform(40, img.rows / 2);
  const cv::Rect r(rng.uniform(0, img.cols - w), rng.uniform(0, img.rows - h),
                   w, h);
  cv::Mat patch = img(r);
  const cv::Scalar a = RandomColour(rng), b = RandomColour(rng);
  const int period = rng.uniform(4, 16);
  const bool checks = rng.uniform(0, 2) == 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool on = checks ? ((x / period + y / period) % 2 == 0)
                             : ((x + y) / period % 2 == 0);
      const cv::Scalar& c = on ? a : b;
      patch.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]),
                    static_cast<uchar>(c[2]));
    }
  }
}

// COIL objects stand on a dark background (grey 20..50 with noise): the
// object is the large bright blobs of the smoothed image, holes filled so
// dark parts of the object stay object.
cv::Mat ObjectMask(const cv::Mat& bgr) {
  cv::Mat gray, mask;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::GaussianBlur(gray, gray, cv::Size(5, 5), 1.5);
  cv::threshold(gray, mask, 45, 255, cv::THRESH_BINARY);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {15, 15}));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  mask.setTo(0);
  for (size_t i = 0; i < contours.size(); ++i) {
    if (cv::contourArea(contours[i]) < 0.002 * mask.total()) continue;
    cv::drawContours(mask, contours, static_cast<int>(i), cv::Scalar(255),
                     cv::FILLED);
  }
  return mask;
}

}  // namespace

const char* VariantName(Variant v) {
  switch (v) {
    case Variant::kClean:
      return "clean";
    case Variant::kLight:
      return "light";
    case Variant::kClutter:
      return "clutter";
    case Variant::kClutterLight:
      return "clutter+light";
    case Variant::kInPlace:
      return "inplace";
    case Variant::kViews3:
      return "views3";
    case Variant::kClutterRegion:
      return "clutter+region";
  }
  return "?";
}

bool LoadCoil(const std::string& dir, Coil* coil, std::string* error) {
  const std::regex name(R"(obj(\d+)__(\d+)\.png)");
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string file = e.path().filename().string();
    if (!std::regex_match(file, m, name)) continue;
    cv::Mat img = cv::imread(e.path().string(), cv::IMREAD_COLOR);
    if (img.empty()) continue;
    coil->objects[std::stoi(m[1])][std::stoi(m[2])] = img;
  }
  if (ec || coil->objects.empty()) {
    *error = "no objN__DEG.png images in " + dir;
    return false;
  }
  return true;
}

cv::Mat ClutterScene(cv::Size size, uint64_t seed) {
  cv::RNG rng(Mix(seed));
  cv::Mat img(size, CV_8UC3);
  // A smooth gradient base (a wall or table under uneven light) plus noise.
  const cv::Scalar c0 = RandomColour(rng), c1 = RandomColour(rng);
  for (int y = 0; y < size.height; ++y) {
    const double t = static_cast<double>(y) / size.height;
    img.row(y).setTo(c0 * (1 - t) + c1 * t);
  }
  cv::Mat noise(size, CV_8UC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 12);
  img += noise;
  for (int i = rng.uniform(2, 5); i > 0; --i) DrawTexture(img, rng);
  for (int i = rng.uniform(15, 30); i > 0; --i) DrawShape(img, rng);
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.6);
  return img;
}

cv::Mat PasteOnClutter(const cv::Mat& object, cv::Size size, uint64_t seed,
                       cv::Rect* box) {
  cv::RNG rng(Mix(seed ^ 0x5DEECE66Dull));
  cv::Mat scene = ClutterScene(size, seed);
  const double scale = rng.uniform(0.8, 1.3);
  cv::Mat obj;
  cv::resize(object, obj, cv::Size(), scale, scale, cv::INTER_LINEAR);
  cv::GaussianBlur(obj, obj, cv::Size(3, 3), 0.5);  // resampling softness
  cv::Mat mask = ObjectMask(obj);
  cv::GaussianBlur(mask, mask, cv::Size(5, 5), 1.5);  // soft edge
  const int x = rng.uniform(0, scene.cols - obj.cols + 1);
  const int y = rng.uniform(0, scene.rows - obj.rows + 1);
  cv::Mat roi = scene(cv::Rect(x, y, obj.cols, obj.rows));
  if (box != nullptr) *box = cv::Rect(x, y, obj.cols, obj.rows);
  for (int r = 0; r < obj.rows; ++r) {
    for (int c = 0; c < obj.cols; ++c) {
      const float a = mask.at<uchar>(r, c) / 255.0f;
      cv::Vec3b& d = roi.at<cv::Vec3b>(r, c);
      const cv::Vec3b s = obj.at<cv::Vec3b>(r, c);
      for (int k = 0; k < 3; ++k) {
        d[k] = cv::saturate_cast<uchar>(a * s[k] + (1 - a) * d[k]);
      }
    }
  }
  return scene;
}

cv::Mat ChangeLighting(const cv::Mat& image, uint64_t seed) {
  cv::RNG rng(Mix(seed ^ 0xC2B2AE3D27D4EB4Full));
  const double contrast = rng.uniform(0.6, 1.4);
  const double brightness = rng.uniform(-40.0, 40.0);
  const double gamma = rng.uniform(0.7, 1.4);
  cv::Mat lut(1, 256, CV_8U);
  for (int i = 0; i < 256; ++i) {
    const double g = 255.0 * std::pow(i / 255.0, gamma);
    lut.at<uchar>(i) = cv::saturate_cast<uchar>(contrast * g + brightness);
  }
  cv::Mat out;
  cv::LUT(image, lut, out);
  return out;
}

namespace {

// A robot's viewpoint a little off the previous one, as a similarity of
// the whole frame: shift up to 4% of the width, scale 0.95..1.05, roll up
// to 3 degrees (borders replicated, as a camera would see more scene).
cv::Mat ShiftViewpoint(const cv::Mat& img, uint64_t seed) {
  cv::RNG rng(Mix(seed ^ 0x243F6A8885A308D3ull));
  const double shift = 0.04 * img.cols;
  const cv::Point2f centre(img.cols / 2.0f, img.rows / 2.0f);
  cv::Mat m = cv::getRotationMatrix2D(centre, rng.uniform(-3.0, 3.0),
                                      rng.uniform(0.95, 1.05));
  m.at<double>(0, 2) += rng.uniform(-shift, shift);
  m.at<double>(1, 2) += rng.uniform(-shift, shift);
  cv::Mat out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR,
                 cv::BORDER_REPLICATE);
  return out;
}

std::string EncodeScene(const cv::Mat& img) {
  std::vector<uchar> buf;
  cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, 90});
  return std::string(buf.begin(), buf.end());
}

}  // namespace

std::string MakeInPlaceFrame(const cv::Mat& object, uint64_t scene_seed,
                             uint64_t view_seed) {
  return EncodeScene(ShiftViewpoint(
      PasteOnClutter(object, cv::Size(320, 240), scene_seed), view_seed));
}

std::string MakeFrame(const cv::Mat& object, Variant v, uint64_t seed,
                      cv::Size scene_size) {
  if (v == Variant::kInPlace) return MakeInPlaceFrame(object, seed, seed);
  if (v == Variant::kClutterRegion) v = Variant::kClutter;
  cv::Mat img = object;
  if (v == Variant::kClutter || v == Variant::kClutterLight) {
    img = PasteOnClutter(object, cv::Size(320, 240), seed);
    if (scene_size != img.size()) cv::resize(img, img, scene_size);
  }
  if (v == Variant::kLight || v == Variant::kClutterLight) {
    img = ChangeLighting(img, seed);
  }
  std::vector<uchar> buf;
  const bool scene = v == Variant::kClutter || v == Variant::kClutterLight;
  cv::imencode(scene ? ".jpg" : ".png", img, buf,
               scene ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 90}
                     : std::vector<int>{});
  return std::string(buf.begin(), buf.end());
}

}  // namespace iom::recog::bench
