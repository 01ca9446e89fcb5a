#include "tests/fuzz/seeds.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "server/recog/key_view.h"
#include "server/recog/recognizer.h"

namespace iom::fuzz {
namespace {

std::vector<std::filesystem::path> CoilImages(const std::string& source_dir) {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path dir =
      std::filesystem::path(source_dir) / "tests/data/coil";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".png") out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Encode(const std::string& ext, const cv::Mat& image,
                   const std::vector<int>& params = {}) {
  std::vector<uchar> buf;
  cv::imencode(ext, image, buf, params);
  return std::string(buf.begin(), buf.end());
}

// A handful of encodings of two fixture images, each a few hundred bytes.
std::vector<Seed> ImageSeeds(const std::string& source_dir) {
  std::vector<Seed> out;
  const std::vector<std::filesystem::path> coil = CoilImages(source_dir);
  for (size_t i = 0; i < coil.size() && i < 2; ++i) {
    const cv::Mat full = cv::imread(coil[i].string(), cv::IMREAD_COLOR);
    if (full.empty()) continue;
    cv::Mat small, grey, wide;
    cv::resize(full, small, cv::Size(24, 24), 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
    cv::resize(full, wide, cv::Size(40, 8), 0, 0, cv::INTER_AREA);
    cv::Mat deep;
    small.convertTo(deep, CV_16UC3, 256);
    const std::string tag = "coil" + std::to_string(i);
    out.push_back({tag + "_24.jpg", Encode(".jpg", small)});
    out.push_back({tag + "_24_q10.jpg",
                   Encode(".jpg", small, {cv::IMWRITE_JPEG_QUALITY, 10})});
    out.push_back({tag + "_24_progressive.jpg",
                   Encode(".jpg", small, {cv::IMWRITE_JPEG_PROGRESSIVE, 1})});
    out.push_back({tag + "_grey.jpg", Encode(".jpg", grey)});
    out.push_back({tag + "_24.png", Encode(".png", small)});
    out.push_back({tag + "_grey.png", Encode(".png", grey)});
    out.push_back({tag + "_16bit.png", Encode(".png", deep)});
    out.push_back({tag + "_40x8.png", Encode(".png", wide)});
  }
  return out;
}

// Key views of the fixture images: each blob twice, prefixed 0 (taken as
// is) and 1 (the harness rewrites the checksum), see key_view_fuzzer.cc.
std::vector<Seed> KeyViewSeeds(const std::string& source_dir) {
  std::vector<Seed> out;
  recog::RecognizerConfig config;
  config.key.max_features = 40;  // small blobs mutate faster
  StatusOr<std::unique_ptr<recog::Recognizer>> recognizer =
      recog::Recognizer::Create(config);
  if (!recognizer.ok()) return out;
  const std::vector<std::filesystem::path> coil = CoilImages(source_dir);
  for (size_t i = 0; i < coil.size() && i < 3; ++i) {
    StatusOr<recog::PreparedImage> prepared =
        (*recognizer)->Prepare(ReadFile(coil[i]), {.key_view_jpeg = false});
    if (!prepared.ok()) continue;
    const std::string blob = recog::EncodeKeyView(prepared->key);
    const std::string tag = coil[i].stem().string();
    out.push_back({tag + ".keyview", std::string(1, '\0') + blob});
    out.push_back({tag + "_crc.keyview", std::string(1, '\1') + blob});
  }
  recog::KeyView empty;
  out.push_back(
      {"empty.keyview", std::string(1, '\1') + recog::EncodeKeyView(empty)});
  return out;
}

}  // namespace

std::vector<Seed> GeneratedSeeds(const std::string& harness,
                                 const std::string& source_dir) {
  if (harness == "image" || harness == "recognizer") {
    return ImageSeeds(source_dir);
  }
  if (harness == "key_view") return KeyViewSeeds(source_dir);
  return {};
}

std::vector<std::string> FixtureDirs(const std::string& harness) {
  if (harness == "task") return {"schema/tasks"};
  if (harness == "image" || harness == "recognizer") {
    return {"tests/data/coil"};
  }
  return {};
}

}  // namespace iom::fuzz
