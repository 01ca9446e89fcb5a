// Surface patterns and shading for Painter fills (see painter.h).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "robot/sim/render/painter.h"
#include "robot/sim/render/rng.h"

namespace iom::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Pattern space: u along the texture's angle, v across it, in pixels,
// centred on the anchor.
struct Frame {
  cv::Point2d anchor;
  double ca, sa;
  int line;  // cv::LINE_AA, or LINE_8 when elements are many and small
  cv::Point2d ToTile(double u, double v) const {
    return anchor + cv::Point2d(u * ca - v * sa, u * sa + v * ca);
  }
  // Pattern-space bounds of the tile, so loops cover it whatever the angle.
  cv::Rect2d Cover(const cv::Mat& tile) const {
    double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
    for (const cv::Point2d c :
         {cv::Point2d(0, 0), cv::Point2d(tile.cols, 0),
          cv::Point2d(0, tile.rows), cv::Point2d(tile.cols, tile.rows)}) {
      const cv::Point2d d = c - anchor;
      const double u = d.x * ca + d.y * sa, v = -d.x * sa + d.y * ca;
      u0 = std::min(u0, u), u1 = std::max(u1, u);
      v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    return {u0, v0, u1 - u0, v1 - v0};
  }
};

cv::Point Px(cv::Point2d p) {
  return {static_cast<int>(std::lround(p.x * 16)),
          static_cast<int>(std::lround(p.y * 16))};
}

void Quad(cv::Mat& tile, const Frame& f, double u0, double v0, double u1,
          double v1, const Color& c) {
  const cv::Point pts[4] = {Px(f.ToTile(u0, v0)), Px(f.ToTile(u1, v0)),
                            Px(f.ToTile(u1, v1)), Px(f.ToTile(u0, v1))};
  cv::fillConvexPoly(tile, pts, 4, c, f.line, 4);
}

int Thick(double px) { return std::max(1, static_cast<int>(std::lround(px))); }

// Bands (stripes), grid lines and checker cells: all axis-aligned in
// pattern space.
void DrawBands(cv::Mat& tile, const Frame& f, double p, Pattern kind,
               const Color& c) {
  const cv::Rect2d cover = f.Cover(tile);
  const double v_start = std::floor(cover.y / p) * p;
  const double u_start = std::floor(cover.x / p) * p;
  for (double v = v_start; v < cover.br().y; v += p) {
    if (kind == Pattern::kStripes) {
      Quad(tile, f, cover.x, v, cover.br().x, v + 0.42 * p, c);
      continue;
    }
    for (double u = u_start; u < cover.br().x; u += p) {
      const long parity = std::lround(u / p) + std::lround(v / p);
      if (kind == Pattern::kChecker && parity % 2 == 0) {
        Quad(tile, f, u, v, u + p, v + p, c);
      } else if (kind == Pattern::kGrid) {
        Quad(tile, f, u, v, u + p, v + 0.1 * p, c);
        Quad(tile, f, u, v, u + 0.1 * p, v + p, c);
      }
    }
  }
}

// Waves, zigzags and wood grain: polylines along u.
void DrawCurves(cv::Mat& tile, const Frame& f, double p, Pattern kind,
                const Color& c, Rng& rng) {
  const cv::Rect2d cover = f.Cover(tile);
  const double step = p / 4.0;
  for (double v = std::floor(cover.y / p) * p; v < cover.br().y; v += p) {
    const double phase = rng.Uniform(0, 2 * kPi);
    const double amp =
        kind == Pattern::kWood ? rng.Uniform(0.05, 0.3) * p : 0.28 * p;
    std::vector<cv::Point> line;
    for (double u = cover.x - step; u < cover.br().x + step; u += step) {
      double dv = 0;
      if (kind == Pattern::kWaves) dv = amp * std::sin(u * kPi / p);
      if (kind == Pattern::kZigzag) {
        dv = amp *
             (2.0 * std::fabs(std::fmod(u / p + 1000.5, 1.0) - 0.5) * 2 - 1);
      }
      if (kind == Pattern::kWood) {
        dv = amp * std::sin(u / (4.0 * p) + phase) +
             0.5 * amp * std::sin(u / (1.3 * p) + 2 * phase);
      }
      line.push_back(Px(f.ToTile(u, v + dv)));
    }
    const double width =
        kind == Pattern::kWood ? rng.Uniform(0.06, 0.16) * p : 0.16 * p;
    const Color ink = kind == Pattern::kWood ? Mix(c, tile.at<cv::Vec3b>(0, 0),
                                                   rng.Uniform(0.0, 0.5))
                                             : c;
    cv::polylines(tile, std::vector<std::vector<cv::Point>>{line}, false, ink,
                  Thick(width), f.line, 4);
  }
}

void DrawDots(cv::Mat& tile, const Frame& f, double p, const Color& c,
              Rng& rng) {
  const cv::Rect2d cover = f.Cover(tile);
  int row = 0;
  for (double v = std::floor(cover.y / p) * p; v < cover.br().y + p;
       v += p * 0.87, ++row) {
    const double shift = (row % 2) * p / 2;
    for (double u = std::floor(cover.x / p) * p - shift; u < cover.br().x + p;
         u += p) {
      const cv::Point2d jitter(rng.Symmetric(0.08 * p),
                               rng.Symmetric(0.08 * p));
      cv::circle(tile, Px(f.ToTile(u, v) + jitter),
                 static_cast<int>(std::lround(0.24 * p * 16)), c, cv::FILLED,
                 f.line, 4);
    }
  }
}

void DrawSpeckle(cv::Mat& tile, double p, const Color& c, Rng& rng, int line) {
  const cv::Vec3b base = tile.at<cv::Vec3b>(0, 0);
  const double count = std::min(2000.0, 1.6 * tile.total() / (p * p));
  for (int i = 0; i < static_cast<int>(count); ++i) {
    const cv::Point2d at(rng.Uniform(0, tile.cols), rng.Uniform(0, tile.rows));
    const double r = rng.Uniform(0.08, 0.3) * p;
    cv::circle(tile, Px(at), static_cast<int>(std::lround(r * 16)),
               Mix(c, Color(base[0], base[1], base[2]), rng.Uniform(0, 0.6)),
               cv::FILLED, line, 4);
  }
}

void DrawRings(cv::Mat& tile, double p, const Color& c, int line) {
  const cv::Point2d centre(tile.cols / 2.0, tile.rows / 2.0);
  const double reach = std::hypot(tile.cols, tile.rows) / 2.0;
  for (double r = p / 2; r < reach; r += p) {
    cv::circle(tile, Px(centre), static_cast<int>(std::lround(r * 16)), c,
               Thick(0.2 * p), line, 4);
  }
}

}  // namespace

void DrawPattern(cv::Mat& tile, cv::Point2d anchor_px, double unit_px,
                 const Texture& texture, uint64_t seed) {
  if (texture.pattern == Pattern::kPlain || tile.empty()) return;
  // A period under 4 px would alias into noise.
  const double p = std::max(4.0, texture.scale * unit_px);
  const double a = texture.angle_deg * kPi / 180.0;
  // Anti-aliasing costs several times more per element; once elements are
  // many and small, the warp and camera blur smooth their edges anyway.
  const double elements = static_cast<double>(tile.total()) / (p * p);
  const int line = elements > 300 ? cv::LINE_8 : cv::LINE_AA;
  const Frame f{anchor_px, std::cos(a), std::sin(a), line};
  Rng rng(seed);
  switch (texture.pattern) {
    case Pattern::kStripes:
    case Pattern::kChecker:
    case Pattern::kGrid:
      DrawBands(tile, f, p, texture.pattern, texture.color);
      break;
    case Pattern::kWaves:
    case Pattern::kZigzag:
    case Pattern::kWood:
      DrawCurves(tile, f, p, texture.pattern, texture.color, rng);
      break;
    case Pattern::kDots:
      DrawDots(tile, f, p, texture.color, rng);
      break;
    case Pattern::kSpeckle:
      DrawSpeckle(tile, p, texture.color, rng, line);
      break;
    case Pattern::kRings:
      DrawRings(tile, p, texture.color, line);
      break;
    case Pattern::kPlain:
    case Pattern::kCount:
      break;
  }
}

namespace {

// The light at a relative position in a shaded part: a multiplier and an
// added white (a specular highlight).
std::pair<double, double> Light(Shading shading, double tx, double ty) {
  switch (shading) {
    case Shading::kCylinder:
    case Shading::kTube: {
      const double t = shading == Shading::kCylinder ? tx : ty;
      const double hl = std::exp(-std::pow((t - 0.3) / 0.07, 2.0));
      return {(0.6 + 0.48 * std::pow(std::sin(kPi * t), 0.6)) * (1 - 0.4 * hl),
              110.0 * hl};
    }
    case Shading::kTopLight:
      return {1.1 - 0.25 * ty, 0.0};
    case Shading::kSphere: {
      const double d = std::hypot(tx - 0.35, ty - 0.3);
      return {1.12 - 0.55 * std::min(1.0, d),
              90.0 * std::exp(-std::pow(d / 0.15, 2.0))};
    }
    case Shading::kFlat:
      break;
  }
  return {1.0, 0.0};
}

}  // namespace

void ApplyShading(cv::Mat& tile, Shading shading) {
  if (shading == Shading::kFlat || tile.empty()) return;
  // The light is tabulated (per column or row for the 1-D shadings, on a
  // coarse grid for the sphere) so that the transcendental functions run a
  // few thousand times, not once per pixel. Cells hold the multiplier x128
  // and the added white, as 8-bit pixels.
  const int fine = shading == Shading::kSphere ? 64 : 256;
  const bool by_row =
      shading == Shading::kTopLight || shading == Shading::kTube;
  const int gx = by_row ? 1 : std::min(fine, tile.cols);
  const int gy = shading == Shading::kCylinder ? 1 : std::min(fine, tile.rows);
  cv::Mat mul_table(gy, gx, CV_8UC1), add_table(gy, gx, CV_8UC1);
  for (int j = 0; j < gy; ++j) {
    for (int i = 0; i < gx; ++i) {
      const auto [m, a] = Light(shading, (i + 0.5) / gx, (j + 0.5) / gy);
      mul_table.at<uint8_t>(j, i) = cv::saturate_cast<uint8_t>(m * 128);
      add_table.at<uint8_t>(j, i) = cv::saturate_cast<uint8_t>(a);
    }
  }
  // One row of per-pixel factors, rebuilt when the table row changes; each
  // pixel row is then two saturating vector operations.
  cv::Mat mul(1, tile.cols, CV_8UC3), add(1, tile.cols, CV_8UC3);
  int loaded = -1;
  for (int y = 0; y < tile.rows; ++y) {
    const int j = y * gy / tile.rows;
    if (j != loaded) {
      for (int x = 0; x < tile.cols; ++x) {
        const int i = x * gx / tile.cols;
        mul.at<cv::Vec3b>(0, x) = cv::Vec3b::all(mul_table.at<uint8_t>(j, i));
        add.at<cv::Vec3b>(0, x) = cv::Vec3b::all(add_table.at<uint8_t>(j, i));
      }
      loaded = j;
    }
    cv::Mat row = tile.row(y);
    cv::multiply(row, mul, row, 1.0 / 128.0);
    cv::add(row, add, row);
  }
}

}  // namespace iom::sim
