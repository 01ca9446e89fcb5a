#include "robot/sim/render/painter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "robot/sim/render/scratch.h"

namespace iom::sim {
namespace {

// Fractional bits of OpenCV's fixed-point drawing coordinates: sub-pixel
// placement keeps small parts from snapping between renders.
constexpr int kShift = 4;
constexpr double kFixed = 1 << kShift;

cv::Rect BoundsPx(const std::vector<cv::Point>& pts) {
  int x0 = pts[0].x, y0 = pts[0].y, x1 = x0, y1 = y0;
  for (const cv::Point& p : pts) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  const int s = static_cast<int>(kFixed);
  return {x0 / s - 1, y0 / s - 1, (x1 - x0) / s + 3, (y1 - y0) / s + 3};
}

// True for RectPoly's output without rounding: corners tl, tr, br, bl.
bool IsUprightRect(const Poly& p) {
  return p.size() == 4 && p[0].y == p[1].y && p[1].x == p[2].x &&
         p[2].y == p[3].y && p[3].x == p[0].x && p[0].x < p[1].x &&
         p[0].y < p[3].y;
}

}  // namespace

Color Hsv(double hue_deg, double saturation, double value) {
  const double h = std::fmod(std::fmod(hue_deg, 360.0) + 360.0, 360.0) / 60.0;
  const double c = value * saturation;
  const double x = c * (1.0 - std::fabs(std::fmod(h, 2.0) - 1.0));
  const double m = value - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  return Color((b + m) * 255.0, (g + m) * 255.0, (r + m) * 255.0);
}

Color Shade(const Color& c, double factor) {
  return Color(std::clamp(c[0] * factor, 0.0, 255.0),
               std::clamp(c[1] * factor, 0.0, 255.0),
               std::clamp(c[2] * factor, 0.0, 255.0));
}

Color Mix(const Color& a, const Color& b, double t) {
  return a * (1.0 - t) + b * t;
}

double Luma(const Color& c) {
  return 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2];
}

Color ContrastInk(const Color& background) {
  return Luma(background) > 120 ? Color(25, 25, 30) : Color(240, 240, 235);
}

Poly RectPoly(const cv::Rect2d& r, double radius) {
  radius = std::clamp(radius, 0.0, std::min(r.width, r.height) / 2.0);
  if (radius <= 0.0) {
    return {r.tl(), {r.x + r.width, r.y}, r.br(), {r.x, r.y + r.height}};
  }
  Poly out;
  const cv::Point2d centres[4] = {{r.x + r.width - radius, r.y + radius},
                                  {r.x + r.width - radius, r.br().y - radius},
                                  {r.x + radius, r.br().y - radius},
                                  {r.x + radius, r.y + radius}};
  constexpr int kSteps = 6;
  for (int corner = 0; corner < 4; ++corner) {
    for (int i = 0; i <= kSteps; ++i) {
      const double a = (corner - 1 + static_cast<double>(i) / kSteps) *
                       std::numbers::pi / 2.0;
      out.push_back(centres[corner] +
                    cv::Point2d(std::cos(a), std::sin(a)) * radius);
    }
  }
  return out;
}

Poly EllipsePoly(cv::Point2d centre, cv::Size2d half_axes, double angle_deg,
                 int points) {
  Poly out;
  out.reserve(static_cast<size_t>(points));
  const double a = angle_deg * std::numbers::pi / 180.0;
  const double ca = std::cos(a), sa = std::sin(a);
  for (int i = 0; i < points; ++i) {
    const double t = 2.0 * std::numbers::pi * i / points;
    const double x = half_axes.width * std::cos(t);
    const double y = half_axes.height * std::sin(t);
    out.push_back(centre + cv::Point2d(x * ca - y * sa, x * sa + y * ca));
  }
  return out;
}

Poly Transformed(const Poly& poly, cv::Point2d pivot, double angle_deg,
                 cv::Point2d shift) {
  const double a = angle_deg * std::numbers::pi / 180.0;
  const double ca = std::cos(a), sa = std::sin(a);
  Poly out;
  out.reserve(poly.size());
  for (const cv::Point2d& p : poly) {
    const cv::Point2d d = p - pivot;
    out.push_back(pivot + shift +
                  cv::Point2d(d.x * ca - d.y * sa, d.x * sa + d.y * ca));
  }
  return out;
}

Painter::Painter(cv::Mat* image, cv::Mat* mask, cv::Point2d origin_px,
                 double unit_px)
    : image_(image), mask_(mask), origin_(origin_px), unit_(unit_px) {}

void Painter::Touch(const cv::Rect& r) {
  const cv::Rect clipped = r & cv::Rect(0, 0, image_->cols, image_->rows);
  if (clipped.empty()) return;
  touched_ = touched_.empty() ? clipped : (touched_ | clipped);
}

std::vector<cv::Point> Painter::Fixed(const Poly& poly) const {
  std::vector<cv::Point> out;
  out.reserve(poly.size());
  for (const cv::Point2d& p : poly) {
    const cv::Point2d px = ToPixel(p) * kFixed;
    out.emplace_back(static_cast<int>(std::lround(px.x)),
                     static_cast<int>(std::lround(px.y)));
  }
  return out;
}

void Painter::Fill(const Poly& poly, const Color& c) {
  if (poly.size() < 3) return;
  const std::vector<std::vector<cv::Point>> pts = {Fixed(poly)};
  Touch(BoundsPx(pts[0]));
  cv::fillPoly(*image_, pts, c, cv::LINE_AA, kShift);
  if (mask_ != nullptr) {
    cv::fillPoly(*mask_, pts, cv::Scalar(255), cv::LINE_AA, kShift);
  }
}

void Painter::Fill(const Poly& poly, const Surface& surface, uint64_t seed) {
  if (poly.size() < 3) return;
  if (surface.texture.pattern == Pattern::kPlain &&
      surface.shading == Shading::kFlat) {
    Fill(poly, surface.color);
    return;
  }
  if (IsUprightRect(poly)) {
    FillRect(poly, surface, seed);
    return;
  }
  std::vector<cv::Point> pts = Fixed(poly);
  const cv::Rect roi =
      BoundsPx(pts) & cv::Rect(0, 0, image_->cols, image_->rows);
  if (roi.empty()) return;
  Touch(roi);
  cv::Mat tile = Scratch(Slot::kTile, roi.size(), CV_8UC3);
  tile.setTo(surface.color);
  double min_x = poly[0].x, min_y = poly[0].y;
  for (const cv::Point2d& p : poly) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
  }
  const cv::Point2d anchor = ToPixel({min_x, min_y}) - cv::Point2d(roi.tl());
  DrawPattern(tile, anchor, unit_, surface.texture, seed);
  ApplyShading(tile, surface.shading);
  const cv::Point offset = -roi.tl() * static_cast<int>(kFixed);
  for (cv::Point& p : pts) p += offset;
  cv::Mat alpha = Scratch(Slot::kTileAlpha, roi.size(), CV_8UC1);
  alpha.setTo(0);
  cv::fillPoly(alpha, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255),
               cv::LINE_AA, kShift);
  cv::Mat dst = (*image_)(roi);
  BlendInto(dst, tile, alpha);
  if (mask_ != nullptr) {
    cv::Mat m = (*mask_)(roi);
    cv::max(m, alpha, m);
  }
}

void Painter::FillRect(const Poly& rect, const Surface& surface,
                       uint64_t seed) {
  // Upright rectangles (walls, floors, box fronts, label bands) are painted
  // in place: no tile, no coverage mask, no blend. Their edges snap to whole
  // pixels, which the warp and camera blur make invisible.
  const cv::Point2d tl = ToPixel(rect[0]), br = ToPixel(rect[2]);
  const cv::Point a(static_cast<int>(std::lround(tl.x)),
                    static_cast<int>(std::lround(tl.y)));
  const cv::Point b(static_cast<int>(std::lround(br.x)),
                    static_cast<int>(std::lround(br.y)));
  const cv::Rect roi =
      cv::Rect(a, b) & cv::Rect(0, 0, image_->cols, image_->rows);
  if (roi.empty()) return;
  Touch(roi);
  cv::Mat tile = (*image_)(roi);
  tile.setTo(surface.color);
  DrawPattern(tile, tl - cv::Point2d(roi.tl()), unit_, surface.texture, seed);
  ApplyShading(tile, surface.shading);
  if (mask_ != nullptr) (*mask_)(roi).setTo(255);
}

void Painter::Outline(const Poly& poly, double width, const Color& c,
                      bool closed) {
  if (poly.size() < 2) return;
  const int thickness =
      std::max(1, static_cast<int>(std::lround(width * unit_)));
  const std::vector<std::vector<cv::Point>> pts = {Fixed(poly)};
  Touch(BoundsPx(pts[0]) + cv::Point(-thickness, -thickness) +
        cv::Size(2 * thickness, 2 * thickness));
  cv::polylines(*image_, pts, closed, c, thickness, cv::LINE_AA, kShift);
  if (mask_ != nullptr) {
    cv::polylines(*mask_, pts, closed, cv::Scalar(255), thickness, cv::LINE_AA,
                  kShift);
  }
}

void Painter::Line(cv::Point2d a, cv::Point2d b, double width, const Color& c) {
  Outline({a, b}, width, c, false);
}

void Painter::Text(std::string_view text, const cv::Rect2d& box, int font,
                   const Color& c) {
  if (text.empty() || box.width <= 0 || box.height <= 0) return;
  const std::string str(text);
  int baseline = 0;
  const cv::Size unit_size = cv::getTextSize(str, font, 1.0, 1, &baseline);
  const double box_w = box.width * unit_, box_h = box.height * unit_;
  const double scale = std::min(box_w / std::max(1, unit_size.width),
                                box_h / std::max(1, unit_size.height));
  if (scale * unit_size.height < 4.0) return;  // too small to be legible
  const int thickness = std::max(1, static_cast<int>(std::lround(scale * 1.4)));
  const cv::Size size = cv::getTextSize(str, font, scale, thickness, &baseline);
  const cv::Point2d centre = ToPixel((box.tl() + box.br()) * 0.5);
  const cv::Point org(
      static_cast<int>(std::lround(centre.x - size.width / 2.0)),
      static_cast<int>(std::lround(centre.y + size.height / 2.0)));
  Touch(cv::Rect(org.x - thickness, org.y - size.height - thickness,
                 size.width + 2 * thickness,
                 size.height + baseline + 2 * thickness));
  cv::putText(*image_, str, org, font, scale, c, thickness, cv::LINE_AA);
  if (mask_ != nullptr) {
    cv::putText(*mask_, str, org, font, scale, cv::Scalar(255), thickness,
                cv::LINE_AA);
  }
}

void Painter::Paste(const cv::Mat& src, const cv::Mat& src_mask,
                    const std::array<cv::Point2d, 4>& quad) {
  std::vector<cv::Point2f> dst_px;
  for (const cv::Point2d& q : quad) {
    const cv::Point2d p = ToPixel(q);
    dst_px.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  }
  const cv::Rect bounds = cv::boundingRect(dst_px) + cv::Size(2, 2);
  const cv::Rect roi = bounds & cv::Rect(0, 0, image_->cols, image_->rows);
  if (roi.empty() || src.empty()) return;
  Touch(roi);
  for (cv::Point2f& p : dst_px) p -= cv::Point2f(roi.tl());
  const float w = static_cast<float>(src.cols),
              h = static_cast<float>(src.rows);
  const std::vector<cv::Point2f> src_px = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  const cv::Mat H = cv::getPerspectiveTransform(src_px, dst_px);
  cv::Mat warped = Scratch(Slot::kPaste, roi.size(), CV_8UC3);
  cv::Mat alpha = Scratch(Slot::kPasteAlpha, roi.size(), CV_8UC1);
  cv::warpPerspective(src, warped, H, roi.size(), cv::INTER_LINEAR);
  cv::warpPerspective(src_mask, alpha, H, roi.size(), cv::INTER_LINEAR);
  cv::Mat dst = (*image_)(roi);
  BlendInto(dst, warped, alpha);
  if (mask_ != nullptr) {
    cv::Mat m = (*mask_)(roi);
    cv::max(m, alpha, m);
  }
}

void BlendInto(cv::Mat& dst, const cv::Mat& src, const cv::Mat& alpha) {
  for (int y = 0; y < dst.rows; ++y) {
    uint8_t* d = dst.ptr<uint8_t>(y);
    const uint8_t* s = src.ptr<uint8_t>(y);
    const uint8_t* a = alpha.ptr<uint8_t>(y);
    for (int x = 0; x < dst.cols; ++x) {
      const int w = a[x];
      if (w == 0) continue;
      if (w == 255) {
        d[3 * x] = s[3 * x];
        d[3 * x + 1] = s[3 * x + 1];
        d[3 * x + 2] = s[3 * x + 2];
        continue;
      }
      for (int ch = 0; ch < 3; ++ch) {
        const int i = 3 * x + ch;
        d[i] = static_cast<uint8_t>((s[i] * w + d[i] * (255 - w) + 127) / 255);
      }
    }
  }
}

}  // namespace iom::sim
