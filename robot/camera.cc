#include "robot/camera.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>
#include <vector>

namespace iom::robot {
namespace {

constexpr int kLiveReadAttempts = 20;
constexpr auto kLiveReadPause = std::chrono::milliseconds(50);

bool AllDigits(const std::string& s) {
  return !s.empty() && s.size() <= 4 &&
         std::all_of(s.begin(), s.end(),
                     [](unsigned char c) { return std::isdigit(c) != 0; });
}

StatusOr<std::string> Encode(const cv::Mat& frame, const FrameSpec& spec) {
  cv::Mat out = frame;
  const int side = std::max(frame.cols, frame.rows);
  if (spec.max_side > 0 && side > spec.max_side) {
    const double scale = static_cast<double>(spec.max_side) / side;
    cv::resize(frame, out, cv::Size(), scale, scale, cv::INTER_AREA);
  }
  std::vector<uchar> bytes;
  const int quality = std::clamp(spec.jpeg_quality, 1, 100);
  if (!cv::imencode(".jpg", out, bytes, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    return Internal("camera: JPEG encoding failed");
  }
  return std::string(bytes.begin(), bytes.end());
}

// An image-sequence pattern's one conversion ("%d", "%03d"), as OpenCV's
// CAP_IMAGES backend takes it; anything else with a '%' is not a pattern.
bool FindSequencePattern(const std::string& source, size_t* at, size_t* len,
                         int* width) {
  const size_t percent = source.find('%');
  if (percent == std::string::npos) return false;
  size_t i = percent + 1;
  int digits = 0;
  while (i < source.size() &&
         std::isdigit(static_cast<unsigned char>(source[i]))) {
    digits = digits * 10 + (source[i] - '0');
    if (digits > 9) return false;
    ++i;
  }
  if (i >= source.size() || source[i] != 'd') return false;
  if (source.find('%', i) != std::string::npos) return false;
  *at = percent;
  *len = i + 1 - percent;
  *width = digits;
  return true;
}

std::string SequenceFile(const std::string& source, size_t at, size_t len,
                         int width, int index) {
  std::string number = std::to_string(index);
  if (static_cast<int>(number.size()) < width) {
    number.insert(0, width - number.size(), '0');
  }
  return source.substr(0, at) + number + source.substr(at + len);
}

// A file source exists when its file does, or, for an image sequence
// ("img%03d.png"), when its first image does: OpenCV starts at 0 or 1.
Status CheckFileSource(const std::string& source, bool* sequence) {
  std::error_code ec;
  size_t at = 0, len = 0;
  int width = 0;
  *sequence = FindSequencePattern(source, &at, &len, &width);
  if (!*sequence) {
    if (std::filesystem::exists(source, ec)) return Status::Ok();
    return NotFound("camera: " + source + ": no such file");
  }
  const std::string first = SequenceFile(source, at, len, width, 0);
  const std::string second = SequenceFile(source, at, len, width, 1);
  if (std::filesystem::exists(first, ec) ||
      std::filesystem::exists(second, ec)) {
    return Status::Ok();
  }
  return NotFound("camera: " + source + ": no such file (an image sequence " +
                  "starts at " + first + " or " + second + ")");
}

}  // namespace

struct VideoCamera::Capturer {
  cv::VideoCapture capture;
};

CameraKind ClassifyCameraSource(const std::string& source) {
  if (AllDigits(source)) return CameraKind::kDevice;
  if (source.find("://") != std::string::npos) return CameraKind::kStream;
  return CameraKind::kFile;
}

StatusOr<std::unique_ptr<VideoCamera>> VideoCamera::Open(
    const std::string& source) {
  try {
    return OpenUnguarded(source);
  } catch (const std::exception& e) {  // cv::Exception included
    return Unavailable("camera: cannot open " + source + ": " + e.what());
  }
}

StatusOr<std::unique_ptr<VideoCamera>> VideoCamera::OpenUnguarded(
    const std::string& source) {
  if (source.empty()) return InvalidArgument("camera: empty source");
  const CameraKind kind = ClassifyCameraSource(source);
  auto capturer = std::make_unique<Capturer>();
  bool opened = false;
  if (kind == CameraKind::kDevice) {
    opened = capturer->capture.open(std::stoi(source));
  } else if (kind == CameraKind::kFile) {
    bool sequence = false;
    IOM_RETURN_IF_ERROR(CheckFileSource(source, &sequence));
    // Not CAP_ANY: it also hands a file name to the gPhoto2 backend, which
    // enumerates every USB camera (and leaks what libusb lists) before
    // giving up on a file it cannot read. A pattern goes to the image
    // sequence reader first, which needs no FFmpeg or GStreamer.
    const std::vector<int> apis =
        sequence ? std::vector<int>{cv::CAP_IMAGES, cv::CAP_FFMPEG}
                 : std::vector<int>{cv::CAP_FFMPEG, cv::CAP_GSTREAMER,
                                    cv::CAP_IMAGES, cv::CAP_OPENCV_MJPEG};
    for (int api : apis) {
      if (capturer->capture.open(source, api)) {
        opened = true;
        break;
      }
    }
    if (!opened) {
      return InvalidArgument("camera: " + source +
                             ": not a video or image OpenCV can read");
    }
  } else {
    opened = capturer->capture.open(source);
  }
  if (!opened) {
    return Unavailable(std::string("camera: cannot open ") +
                       (kind == CameraKind::kDevice ? "device " : "stream ") +
                       source);
  }
  if (kind != CameraKind::kFile) {
    capturer->capture.set(cv::CAP_PROP_BUFFERSIZE, 1);
  }
  return std::unique_ptr<VideoCamera>(
      new VideoCamera(source, kind, std::move(capturer)));
}

VideoCamera::VideoCamera(std::string source, CameraKind kind,
                         std::unique_ptr<Capturer> capturer)
    : source_(std::move(source)), kind_(kind), capturer_(std::move(capturer)) {}

VideoCamera::~VideoCamera() = default;

StatusOr<std::string> VideoCamera::Capture(const FrameSpec& spec) {
  try {
    return CaptureUnguarded(spec);
  } catch (const std::exception& e) {  // cv::Exception included
    return Unavailable("camera: " + source_ + ": " + e.what());
  }
}

StatusOr<std::string> VideoCamera::CaptureUnguarded(const FrameSpec& spec) {
  cv::Mat frame;
  if (kind_ == CameraKind::kFile) {
    if (!capturer_->capture.read(frame) || frame.empty()) {
      return NotFound("camera: " + source_ + ": no more frames");
    }
    return Encode(frame, spec);
  }
  for (int attempt = 0; attempt < kLiveReadAttempts; ++attempt) {
    if (capturer_->capture.read(frame) && !frame.empty()) {
      return Encode(frame, spec);
    }
    std::this_thread::sleep_for(kLiveReadPause);
  }
  return Unavailable("camera: " + source_ + " delivers no frames");
}

}  // namespace iom::robot
