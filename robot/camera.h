// The robot's camera: where the encounter's frames come from. FrameSource
// is the interface the encounter loop uses; VideoCamera is the OpenCV
// VideoCapture adapter (the only OpenCV user in robot/ outside its tests).
//
// A source string names a device index ("0"), a video or image file
// ("approach.avi", "/dev/video2"), an image sequence ("frames/img%03d.png":
// one printf-style %d or %0Nd, numbered from 0 or 1), or a stream URL
// ("rtsp://cam/1", "http://cam:8080/video"; anything with "://").
//
// Thread-safety: a FrameSource is used by one thread at a time.
#ifndef IOM_ROBOT_CAMERA_H_
#define IOM_ROBOT_CAMERA_H_

#include <memory>
#include <string>

#include "proto/status.h"

namespace iom::robot {

// How a captured frame is delivered: downscaled (aspect kept) so that its
// longer side is at most max_side pixels (never upscaled), JPEG-encoded.
struct FrameSpec {
  int max_side = 640;
  int jpeg_quality = 90;  // 1..100
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame as JPEG bytes. kNotFound when a file has no more frames;
  // kUnavailable when a device or stream delivers none.
  virtual StatusOr<std::string> Capture(const FrameSpec& spec) = 0;
  virtual std::string Describe() const = 0;
};

enum class CameraKind { kDevice, kFile, kStream };
CameraKind ClassifyCameraSource(const std::string& source);

class VideoCamera final : public FrameSource {
 public:
  // Opens the source. A missing file is kNotFound, one OpenCV cannot decode
  // kInvalidArgument, a device or stream that does not open kUnavailable;
  // each message names the source.
  static StatusOr<std::unique_ptr<VideoCamera>> Open(const std::string& source);
  ~VideoCamera() override;

  // Live sources (devices, streams) keep a one-frame buffer, so a capture
  // is of the present, not of what queued while the robot moved; a few
  // empty reads are tolerated while a device warms up.
  StatusOr<std::string> Capture(const FrameSpec& spec) override;
  std::string Describe() const override { return source_; }
  CameraKind kind() const { return kind_; }

 private:
  struct Capturer;
  VideoCamera(std::string source, CameraKind kind,
              std::unique_ptr<Capturer> capturer);
  // The work of Open and Capture, which turn OpenCV's exceptions into
  // statuses.
  static StatusOr<std::unique_ptr<VideoCamera>> OpenUnguarded(
      const std::string& source);
  StatusOr<std::string> CaptureUnguarded(const FrameSpec& spec);

  std::string source_;
  CameraKind kind_;
  std::unique_ptr<Capturer> capturer_;
};

}  // namespace iom::robot

#endif  // IOM_ROBOT_CAMERA_H_
