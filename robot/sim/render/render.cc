#include "robot/sim/render/render.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "robot/sim/render/objects.h"
#include "robot/sim/render/painter.h"
#include "robot/sim/render/rng.h"
#include "robot/sim/render/scene.h"
#include "robot/sim/render/scratch.h"

namespace iom::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr uint64_t kShadowSalt = 0x5d;
constexpr uint64_t kNoiseSalt = 0x9e;
// Horizontal field of view of the simulated camera.
constexpr double kFovDeg = 60.0;
// Frame sizes Render accepts; others are clamped into this range.
constexpr int kMinSide = 16, kMaxSide = 8192;

// Maps object-canvas pixels to frame pixels: the canvas is a plane facing
// the camera, turned by yaw/pitch/roll about the body centre and projected
// through a pinhole. At zero angles the map is a pure translation, because
// the canvas is drawn at the frame's resolution.
struct Projection {
  cv::Matx33d rotation;
  cv::Point2d canvas_centre, frame_centre;
  double focal;

  cv::Point2d operator()(cv::Point2d q) const {
    const cv::Vec3d p =
        rotation * cv::Vec3d(q.x - canvas_centre.x, q.y - canvas_centre.y, 0);
    const double z = focal + p[2];
    return frame_centre + cv::Point2d(p[0], p[1]) * (focal / z);
  }
};

Projection MakeProjection(const ViewConditions& v, cv::Point2d canvas_centre,
                          cv::Size frame) {
  const double y = v.yaw_deg * kDeg, x = v.pitch_deg * kDeg,
               z = v.roll_deg * kDeg;
  const cv::Matx33d ry(std::cos(y), 0, std::sin(y), 0, 1, 0, -std::sin(y), 0,
                       std::cos(y));
  const cv::Matx33d rx(1, 0, 0, 0, std::cos(x), -std::sin(x), 0, std::sin(x),
                       std::cos(x));
  const cv::Matx33d rz(std::cos(z), -std::sin(z), 0, std::sin(z), std::cos(z),
                       0, 0, 0, 1);
  const cv::Point2d centre(frame.width * (0.5 + v.offset_x),
                           frame.height * (0.5 + v.offset_y));
  const double focal = frame.width / (2.0 * std::tan(kFovDeg / 2 * kDeg));
  return {rz * rx * ry, canvas_centre, centre, focal};
}

// A soft contact shadow where the object meets the floor.
void ContactShadow(cv::Mat& frame, const std::array<cv::Point2d, 2>& feet,
                   double strength) {
  const double w = std::hypot(feet[1].x - feet[0].x, feet[1].y - feet[0].y);
  const cv::Point2d c = (feet[0] + feet[1]) * 0.5;
  const cv::Rect roi = cv::Rect(cv::Point(static_cast<int>(c.x - 0.7 * w),
                                          static_cast<int>(c.y - 0.12 * w)),
                                cv::Size(static_cast<int>(1.4 * w),
                                         static_cast<int>(0.24 * w))) &
                       cv::Rect(0, 0, frame.cols, frame.rows);
  if (roi.width < 4 || roi.height < 4) return;
  cv::Mat shadow = cv::Mat::zeros(roi.size(), CV_8UC1);
  cv::ellipse(shadow, cv::Point2d(c.x - roi.x, c.y - roi.y),
              cv::Size2d(0.55 * w, 0.05 * w), 0, 0, 360,
              cv::Scalar(255 * strength), cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(shadow, shadow, cv::Size(0, 0), std::max(1.0, 0.03 * w));
  cv::Mat dark = cv::Mat::zeros(roi.size(), CV_8UC3);
  cv::Mat dst = frame(roi);
  BlendInto(dst, dark, shadow);
}

// Where the object goes: the canvas it is drawn on (at the frame's
// resolution) and the projection of that canvas into the frame.
struct Placement {
  double unit;         // canvas pixels per model unit
  cv::Rect2d extent;   // model-space area of the canvas
  cv::Point2d origin;  // canvas pixel of the model origin
  Projection project;

  cv::Point2d Body(double x, double y) const {
    return project(origin + cv::Point2d(x, y) * unit);
  }
};

Placement Place(const Appearance& a, const ViewConditions& v,
                const RenderState& s, cv::Size frame) {
  const double scale = std::clamp(v.scale, 0.05, 1.5);
  const double unit = scale * std::min(frame.width / a.aspect,
                                       static_cast<double>(frame.height));
  const cv::Rect2d extent = ObjectExtent(a, s);
  const cv::Point2d origin = -extent.tl() * unit;
  return {
      unit, extent, origin,
      MakeProjection(v, origin + cv::Point2d(a.aspect / 2, 0.5) * unit, frame)};
}

// What the object stands on, once the scene is more than a plain backdrop.
Support SupportFor(TaskKind kind) {
  switch (kind) {
    case TaskKind::kDoor:
    case TaskKind::kCabinet:
    case TaskKind::kSafe:
      return Support::kFloor;
    case TaskKind::kWindow:
      return Support::kNone;
    default:
      return Support::kTable;
  }
}

// Projects the `drawn` part of the canvas (with its coverage mask) into
// the frame and blends it over what is there. Only the part of the frame
// the canvas can reach is warped.
void WarpOnto(cv::Mat& frame, const cv::Mat& canvas, const cv::Mat& mask,
              const cv::Rect& drawn, const Projection& project) {
  std::vector<cv::Point2f> from, to;
  for (const cv::Point2d q :
       {cv::Point2d(drawn.tl()), cv::Point2d(drawn.br().x, drawn.y),
        cv::Point2d(drawn.br()), cv::Point2d(drawn.x, drawn.br().y)}) {
    from.emplace_back(static_cast<float>(q.x - drawn.x),
                      static_cast<float>(q.y - drawn.y));
    const cv::Point2d t = project(q);
    to.emplace_back(static_cast<float>(t.x), static_cast<float>(t.y));
  }
  const cv::Rect reach = (cv::boundingRect(to) + cv::Size(2, 2)) &
                         cv::Rect(0, 0, frame.cols, frame.rows);
  if (reach.empty()) return;
  for (cv::Point2f& t : to) t -= cv::Point2f(reach.tl());
  const cv::Mat h = cv::getPerspectiveTransform(from, to);
  cv::Mat warped = Scratch(Slot::kWarp, reach.size(), CV_8UC3);
  cv::Mat alpha = Scratch(Slot::kWarpAlpha, reach.size(), CV_8UC1);
  cv::warpPerspective(canvas(drawn), warped, h, reach.size(), cv::INTER_LINEAR);
  cv::warpPerspective(mask(drawn), alpha, h, reach.size(), cv::INTER_LINEAR);
  cv::Mat dst = frame(reach);
  BlendInto(dst, warped, alpha);
}

// Draws the object and composites it into `frame`; returns its body box.
cv::Rect2d CompositeObject(cv::Mat& frame, const Appearance& a,
                           const ViewConditions& v, const RenderState& s,
                           const Placement& place) {
  const cv::Size canvas_size(
      static_cast<int>(std::ceil(place.extent.width * place.unit)),
      static_cast<int>(std::ceil(place.extent.height * place.unit)));
  cv::Mat canvas = Scratch(Slot::kCanvas, canvas_size, CV_8UC3);
  cv::Mat mask = Scratch(Slot::kCanvasMask, canvas_size, CV_8UC1);
  canvas.setTo(0);
  mask.setTo(0);
  Painter painter(&canvas, &mask, place.origin, place.unit);
  DrawObject(painter, a, s);
  if (painter.touched().empty()) return {};
  if (v.background > 0) {
    ContactShadow(frame, {place.Body(0, 1), place.Body(a.aspect, 1)},
                  0.5 * v.background);
  }
  WarpOnto(frame, canvas, mask, painter.touched(), place.project);
  std::vector<cv::Point2f> corners;
  for (const cv::Point2d c : {place.Body(0, 0), place.Body(a.aspect, 0),
                              place.Body(a.aspect, 1), place.Body(0, 1)}) {
    corners.emplace_back(static_cast<float>(c.x), static_cast<float>(c.y));
  }
  return cv::boundingRect(corners);
}

// Gain, colour temperature, a brightness ramp, a soft cast shadow and bias,
// applied per pixel from a coarse light map (light varies slowly).
void ApplyLighting(cv::Mat& frame, const ViewConditions& v) {
  if (v.gain == 1.0 && v.bias == 0.0 && v.color_temp == 0.0 &&
      v.gradient == 0.0 && v.shadow == 0.0) {
    return;
  }
  Rng rng(MixSeed(v.seed, kShadowSalt));
  const cv::Point2d shadow_at(rng.Uniform(0, 1), rng.Uniform(0, 1));
  const double shadow_r = rng.Uniform(0.2, 0.45);
  const double ca = std::cos(v.gradient_angle_deg * kDeg),
               sa = std::sin(v.gradient_angle_deg * kDeg);
  const double t = std::clamp(v.color_temp, -1.0, 1.0);
  const double gains[3] = {1.0 + 0.22 * t, 1.0, 1.0 - 0.22 * t};
  // The map holds per-channel factors x128 (0 .. 2), so the full-resolution
  // pass is one saturating 8-bit multiply.
  cv::Mat light(
      cv::Size(std::max(2, frame.cols / 8), std::max(2, frame.rows / 8)),
      CV_8UC3);
  for (int y = 0; y < light.rows; ++y) {
    for (int x = 0; x < light.cols; ++x) {
      const double tx = (x + 0.5) / light.cols, ty = (y + 0.5) / light.rows;
      const double ramp =
          1.0 + v.gradient * 2.0 * ((tx - 0.5) * ca + (ty - 0.5) * sa);
      const double d =
          std::hypot(tx - shadow_at.x, (ty - shadow_at.y) * 0.75) / shadow_r;
      const double l =
          v.gain * ramp *
          (1.0 - std::clamp(v.shadow, 0.0, 1.0) * std::exp(-d * d));
      for (int ch = 0; ch < 3; ++ch) {
        light.at<cv::Vec3b>(y, x)[ch] =
            cv::saturate_cast<uint8_t>(128.0 * l * gains[ch]);
      }
    }
  }
  cv::Mat full = Scratch(Slot::kLight, frame.size(), CV_8UC3);
  cv::resize(light, full, frame.size(), 0, 0, cv::INTER_LINEAR);
  cv::multiply(frame, full, frame, 1.0 / 128.0);
  if (v.bias != 0.0) cv::add(frame, cv::Scalar::all(v.bias), frame);
}

// A fixed field of unit Gaussian noise (in 1/16ths) shared by every frame,
// each frame reading it from its own seeded offset: drawing fresh Gaussian
// samples for every pixel would cost more than the rest of the frame.
constexpr int kNoiseRows = 1024, kNoiseCols = 4096;

const cv::Mat& NoiseField() {
  static const cv::Mat field = [] {
    cv::Mat f(kNoiseRows, kNoiseCols, CV_8SC1);
    cv::RNG rng(0x6e6f697365ULL);
    rng.fill(f, cv::RNG::NORMAL, 0.0, 16.0);
    return f;
  }();
  return field;
}

void AddNoise(cv::Mat& frame, double sigma, uint64_t seed) {
  const cv::Mat& field = NoiseField();
  Rng rng(seed);
  const int oy = rng.Int(0, kNoiseRows - 1), ox = rng.Int(0, kNoiseCols - 1);
  cv::Mat channels = frame.reshape(1);  // rows x (cols * 3), same pixels
  // Walk the frame in blocks that map onto the field without wrapping.
  for (int y = 0; y < channels.rows;) {
    const int fy = (oy + y) % kNoiseRows;
    const int h = std::min(channels.rows - y, kNoiseRows - fy);
    for (int x = 0; x < channels.cols;) {
      const int fx = (ox + x) % kNoiseCols;
      const int w = std::min(channels.cols - x, kNoiseCols - fx);
      cv::Mat noise = Scratch(Slot::kNoise, {w, h}, CV_16SC1);
      field(cv::Rect(fx, fy, w, h)).convertTo(noise, CV_16S, sigma / 16.0);
      cv::Mat dst = channels(cv::Rect(x, y, w, h));
      cv::add(dst, noise, dst, cv::noArray(), CV_8U);
      x += w;
    }
    y += h;
  }
}

// Optics blur, then sensor noise. Compression is left to EncodeJpeg at the
// view's quality: the frame is JPEG-encoded on its way to iomd anyway, and
// encoding it twice would only cost time.
void ApplySensor(cv::Mat& frame, const ViewConditions& v) {
  if (v.blur_sigma > 0.05)
    cv::GaussianBlur(frame, frame, cv::Size(0, 0), v.blur_sigma);
  if (v.noise_sigma > 0.0)
    AddNoise(frame, v.noise_sigma, MixSeed(v.seed, kNoiseSalt));
}

// A finite value within [lo, hi]; `fallback` for NaN and infinities.
double Bounded(double v, double lo, double hi, double fallback) {
  return std::isfinite(v) ? std::clamp(v, lo, hi) : fallback;
}

// Conditions the renderer can honour: angles short of edge-on, light and
// noise within what a camera records, bounded work for clutter. Callers may
// pass anything.
ViewConditions Sanitized(const ViewConditions& v) {
  const ViewConditions d;  // canonical defaults
  ViewConditions out = v;
  out.yaw_deg = Bounded(v.yaw_deg, -60, 60, 0);
  out.pitch_deg = Bounded(v.pitch_deg, -60, 60, 0);
  out.roll_deg = Bounded(v.roll_deg, -180, 180, 0);
  out.scale = Bounded(v.scale, 0.05, 1.5, d.scale);
  out.offset_x = Bounded(v.offset_x, -1, 1, 0);
  out.offset_y = Bounded(v.offset_y, -1, 1, 0);
  out.gain = Bounded(v.gain, 0, 4, 1);
  out.bias = Bounded(v.bias, -255, 255, 0);
  out.color_temp = Bounded(v.color_temp, -1, 1, 0);
  out.gradient = Bounded(v.gradient, 0, 1, 0);
  out.shadow = Bounded(v.shadow, 0, 1, 0);
  out.blur_sigma = Bounded(v.blur_sigma, 0, 20, 0);
  out.noise_sigma = Bounded(v.noise_sigma, 0, 100, 0);
  out.jpeg_quality = std::clamp(v.jpeg_quality, 1, 100);
  out.background = Bounded(v.background, 0, 1, 0);
  out.clutter = std::clamp(v.clutter, 0, 200);
  out.occlusion = Bounded(v.occlusion, 0, 0.9, 0);
  return out;
}

RenderState Sanitized(const RenderState& s) {
  RenderState out = s;
  out.open = Bounded(s.open, 0, 1, 0);
  out.lift = Bounded(s.lift, 0, 1, 0);
  out.turn = Bounded(s.turn, -1000, 1000, 0);
  return out;
}

}  // namespace

ViewConditions RandomView(uint64_t seed, double difficulty,
                          const ViewRanges& r) {
  const double d = std::clamp(difficulty, 0.0, 1.0);
  ViewConditions v;
  v.seed = seed;
  if (d <= 0.0) return v;
  Rng rng(MixSeed(seed, 0x71e3));
  v.yaw_deg = rng.Symmetric(r.yaw_deg * d);
  v.pitch_deg = rng.Symmetric(r.pitch_deg * d);
  v.roll_deg = rng.Symmetric(r.roll_deg * d);
  v.scale = ViewConditions{}.scale + rng.Symmetric(r.scale_spread * d);
  v.offset_x = rng.Symmetric(r.offset * d);
  v.offset_y = rng.Symmetric(r.offset * d);
  v.gain = 1.0 + rng.Symmetric(r.gain * d);
  v.bias = rng.Symmetric(r.bias * d);
  v.color_temp = rng.Symmetric(r.color_temp * d);
  v.gradient = rng.Uniform(0, r.gradient * d);
  v.gradient_angle_deg = rng.Uniform(0, 360);
  v.shadow = rng.Uniform(0, r.shadow * d);
  v.blur_sigma = rng.Uniform(0, r.blur_sigma * d);
  v.noise_sigma = rng.Uniform(0.3, 1.0) * r.noise_sigma * d;
  const double quality_drop =
      rng.Uniform(0, 1) * d * (95 - std::min(95, r.jpeg_quality_min));
  v.jpeg_quality = 95 - static_cast<int>(std::lround(quality_drop));
  v.background = std::min(1.0, rng.Uniform(0.5, 1.0) * d * 1.5);
  v.clutter =
      static_cast<int>(std::lround(rng.Uniform(0.4, 1.0) * d * r.clutter_max));
  // Most encounters are unobstructed; the harder the more often they are not.
  const bool occluded = rng.Chance(0.2 + 0.5 * d);
  v.occlusion = occluded ? rng.Uniform(0.25, 1.0) * r.occlusion_max * d : 0.0;
  return v;
}

cv::Mat Render(const Appearance& appearance, const ViewConditions& raw_view,
               const RenderState& raw_state, cv::Size size) {
  size.width = std::clamp(size.width, kMinSide, kMaxSide);
  size.height = std::clamp(size.height, kMinSide, kMaxSide);
  const ViewConditions view = Sanitized(raw_view);
  const RenderState state = Sanitized(raw_state);
  const Placement place = Place(appearance, view, state, size);
  const cv::Point2d base =
      (place.Body(0, 1) + place.Body(appearance.aspect, 1)) * 0.5;
  cv::Mat frame =
      RenderBackground(view, size, SupportFor(appearance.kind), base.y);
  const cv::Rect2d box = CompositeObject(frame, appearance, view, state, place);
  DrawOccluder(frame, box, view);
  ApplyLighting(frame, view);
  ApplySensor(frame, view);
  return frame;
}

std::string EncodeJpeg(const cv::Mat& image, int quality) {
  if (image.empty() || image.type() != CV_8UC3) return {};
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".jpg", image, bytes,
                    {cv::IMWRITE_JPEG_QUALITY, std::clamp(quality, 1, 100)})) {
    return {};
  }
  return std::string(bytes.begin(), bytes.end());
}

StatusOr<cv::Mat> DecodeImage(std::string_view bytes) {
  if (bytes.empty()) return InvalidArgument("empty image");
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                       const_cast<char*>(bytes.data()));
  cv::Mat image = cv::imdecode(buffer, cv::IMREAD_COLOR);
  if (image.empty())
    return InvalidArgument("not a decodable JPEG or PNG image");
  return image;
}

}  // namespace iom::sim
