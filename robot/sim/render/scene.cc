#include "robot/sim/render/scene.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "robot/sim/render/painter.h"
#include "robot/sim/render/parts.h"
#include "robot/sim/render/rng.h"

namespace iom::sim {
namespace {

constexpr uint64_t kBackgroundSalt = 0xb6;
constexpr uint64_t kOccluderSalt = 0x0cc;

std::string Word(Rng& rng) {
  static constexpr std::string_view kParts[] = {
      "TO", "MA",  "RI", "ZEN", "KO", "LU",  "PAX", "VE", "DRO", "SAN",
      "NE", "FLO", "GA", "BIX", "MU", "TRA", "OL",  "QI", "WEN", "YU"};
  std::string out;
  for (int i = rng.Int(2, 3); i > 0; --i) out += rng.Pick(kParts);
  return out;
}

Color RoomColor(Rng& rng) {
  return Hsv(rng.Uniform(0, 360), rng.Uniform(0.05, 0.45),
             rng.Uniform(0.35, 0.9));
}

// Clutter items, in frame heights, standing with their base between
// stand_lo and stand_hi (pictures hang on the wall above stand_lo). Each is
// something found in a room: boxes, mugs, books, pictures, plants, balls.
void DrawItem(Painter& p, Rng& rng, double width, double stand_lo,
              double stand_hi) {
  const int kind = rng.Int(0, 5);
  const double s = rng.Uniform(0.07, 0.2);
  const double x = rng.Uniform(-0.05, width + 0.05);
  const double base = rng.Uniform(stand_lo, stand_hi);
  const double floor = stand_lo;
  const Color c =
      Hsv(rng.Uniform(0, 360), rng.Uniform(0.2, 0.9), rng.Uniform(0.25, 0.95));
  switch (kind) {
    case 0: {  // a printed carton
      const cv::Rect2d front(x, base - s, s * rng.Uniform(0.8, 1.6), s);
      DrawBox(p, front, 0.3 * s, Surface{c, {}, Shading::kFlat}, 0);
      p.Text(Word(rng),
             {front.x + 0.1 * s, front.y + 0.3 * s, front.width - 0.2 * s,
              0.3 * s},
             cv::FONT_HERSHEY_DUPLEX, ContrastInk(c));
      break;
    }
    case 1: {  // a mug
      p.Outline(
          EllipsePoly({x + 0.55 * s, base - 0.45 * s}, {0.18 * s, 0.2 * s}),
          0.06 * s, c);
      p.Fill(RectPoly({x, base - 0.8 * s, 0.55 * s, 0.8 * s}, 0.05 * s),
             Surface{c, {}, Shading::kCylinder}, 0);
      break;
    }
    case 2: {  // a stack of books
      double y = base;
      for (int i = rng.Int(2, 5); i > 0; --i) {
        const double h = rng.Uniform(0.15, 0.3) * s,
                     w = rng.Uniform(0.9, 1.5) * s;
        const double dx = rng.Symmetric(0.1 * s);
        const Color b = Hsv(rng.Uniform(0, 360), rng.Uniform(0.3, 0.8),
                            rng.Uniform(0.3, 0.8));
        p.Rect({x + dx, y - h, w, h}, b, 0.01 * s);
        p.Line({x + dx + 0.1 * w, y - h / 2}, {x + dx + 0.6 * w, y - h / 2},
               0.02 * s, ContrastInk(b));
        y -= h;
      }
      break;
    }
    case 3: {  // a picture on the wall
      const cv::Rect2d f(x, rng.Uniform(0.02, std::max(0.03, floor - 1.6 * s)),
                         1.3 * s, s);
      p.Rect(f, Shade(c, 0.5));
      const cv::Rect2d art(f.x + 0.08 * s, f.y + 0.08 * s, f.width - 0.16 * s,
                           f.height - 0.16 * s);
      Texture t{static_cast<Pattern>(
                    rng.Int(1, static_cast<int>(Pattern::kCount) - 1)),
                RoomColor(rng), rng.Uniform(0.01, 0.04), rng.Uniform(0, 180)};
      p.Fill(RectPoly(art), Surface{RoomColor(rng), t, Shading::kFlat},
             rng.Next());
      break;
    }
    case 4: {  // a potted plant
      p.Fill(Poly{{x, base - 0.4 * s},
                  {x + 0.5 * s, base - 0.4 * s},
                  {x + 0.42 * s, base},
                  {x + 0.08 * s, base}},
             Surface{c, {}, Shading::kCylinder}, 0);
      for (int i = 0; i < 7; ++i) {
        const Color leaf = Hsv(rng.Uniform(80, 140), rng.Uniform(0.4, 0.9),
                               rng.Uniform(0.25, 0.65));
        p.Fill(EllipsePoly({x + 0.25 * s + rng.Symmetric(0.35 * s),
                            base - 0.4 * s - rng.Uniform(0.1, 0.6) * s},
                           {0.22 * s, 0.07 * s}, rng.Uniform(0, 180)),
               leaf);
      }
      break;
    }
    default: {  // a ball
      const double r = 0.35 * s;
      p.Fill(EllipsePoly({x, base - r}, {r, r}),
             Surface{c, {}, Shading::kSphere}, 0);
      p.Line({x - r, base - r}, {x + r, base - r}, 0.1 * r, ContrastInk(c));
      break;
    }
  }
}

}  // namespace

cv::Mat RenderBackground(const ViewConditions& view, cv::Size size,
                         Support support, double base_y) {
  cv::Mat frame(size, CV_8UC3, kBackdrop);
  const double v = std::clamp(view.background, 0.0, 1.0);
  if (v <= 0.0 && view.clutter <= 0) return frame;
  Rng rng(MixSeed(view.seed, kBackgroundSalt));
  Painter p(&frame, nullptr, {0, 0}, size.height);
  const double width = static_cast<double>(size.width) / size.height;
  const double base = base_y / size.height;
  double floor = rng.Uniform(0.55, 0.8);
  if (support == Support::kFloor) floor = std::clamp(base - 0.03, 0.2, 0.97);
  const Color wall = Mix(kBackdrop, RoomColor(rng), v);
  const Color ground = Mix(Shade(kBackdrop, 0.85), RoomColor(rng), v);
  // Wallpaper and flooring patterns, faint in proportion to the variation.
  const Texture wall_tex{
      static_cast<Pattern>(rng.Int(0, static_cast<int>(Pattern::kCount) - 1)),
      Mix(wall, RoomColor(rng), 0.25 * v), rng.Uniform(0.03, 0.1),
      rng.Uniform(0, 180)};
  const Texture floor_tex{rng.Chance(0.5) ? Pattern::kWood : Pattern::kChecker,
                          Mix(ground, Shade(ground, 0.6), v),
                          rng.Uniform(0.04, 0.12), 0.0};
  p.Fill(RectPoly({0, 0, width, floor}),
         Surface{wall, wall_tex, Shading::kFlat}, rng.Next());
  p.Fill(RectPoly({0, floor, width, 1.0 - floor}),
         Surface{ground, floor_tex, Shading::kFlat}, rng.Next());
  p.Rect({0, floor - 0.01, width, 0.015}, Shade(wall, 0.75));  // skirting
  double stand_lo = floor + 0.02, stand_hi = 1.05;  // where clutter stands
  if (support == Support::kTable && base < 0.97) {
    // A counter: its top seen slightly from above, a front edge, cupboards.
    const Color top = Mix(Shade(kBackdrop, 0.9), RoomColor(rng), v);
    const Texture grain{rng.Chance(0.5) ? Pattern::kWood : Pattern::kSpeckle,
                        Mix(top, Shade(top, 0.7), v), rng.Uniform(0.01, 0.03),
                        0.0};
    const double back = base - 0.06, front = base + 0.05;
    p.Fill(RectPoly({0, front, width, 1.0 - front}),
           Surface{Shade(top, 0.75),
                   {Pattern::kGrid, Shade(top, 0.55), 0.35, 0},
                   Shading::kFlat},
           0);
    p.Fill(RectPoly({0, back, width, front - back}),
           Surface{top, grain, Shading::kTopLight}, rng.Next());
    p.Rect({0, front, width, 0.025}, Shade(top, 0.6));
    stand_lo = back + 0.01;
    stand_hi = front;
  }
  for (int i = 0; i < view.clutter; ++i) {
    DrawItem(p, rng, width, stand_lo, stand_hi);
  }
  return frame;
}

namespace {

enum class Occluder { kArm, kCarton, kPlant };

// A robot arm reaching in along its long axis, ending in a two-finger
// gripper; `dir` points from the frame edge towards the object.
void DrawArm(Painter& p, Rng& rng, const cv::Rect2d& r, cv::Point2d dir) {
  const Color metal =
      Hsv(rng.Uniform(190, 230), rng.Uniform(0, 0.15), rng.Uniform(0.3, 0.9));
  const bool horizontal = dir.y == 0;
  const double thick = horizontal ? r.height : r.width;
  const double len = horizontal ? r.width : r.height;
  const cv::Point2d tip = (r.tl() + r.br()) * 0.5 + dir * (len / 2);
  const cv::Point2d across(dir.y, dir.x);
  // Gripper fingers at the tip, then the wrist, then the forearm tube.
  for (double side : {-0.3, 0.3}) {
    const cv::Point2d c = tip - dir * (0.2 * thick) + across * (side * thick);
    const cv::Size2d half = horizontal ? cv::Size2d(0.2 * thick, 0.09 * thick)
                                       : cv::Size2d(0.09 * thick, 0.2 * thick);
    p.Fill(RectPoly({c.x - half.width, c.y - half.height, 2 * half.width,
                     2 * half.height},
                    0.05 * thick),
           Color(40, 40, 45));
  }
  const cv::Rect2d tube =
      horizontal
          ? cv::Rect2d(dir.x > 0 ? r.x : r.x + 0.35 * thick, r.y + 0.15 * thick,
                       len - 0.35 * thick, 0.7 * thick)
          : cv::Rect2d(r.x + 0.15 * thick, dir.y > 0 ? r.y : r.y + 0.35 * thick,
                       0.7 * thick, len - 0.35 * thick);
  p.Fill(RectPoly(tube, 0.2 * thick),
         Surface{metal, {}, horizontal ? Shading::kTube : Shading::kCylinder},
         0);
  const cv::Point2d wrist = tip - dir * (0.45 * thick);
  p.Fill(EllipsePoly(wrist, {0.42 * thick, 0.42 * thick}),
         Surface{Shade(metal, 0.7), {}, Shading::kSphere}, 0);
  p.Circle(wrist, 0.15 * thick,
           Hsv(rng.Uniform(0, 360), 0.7, 0.9));  // status light
}

void DrawPlant(Painter& p, Rng& rng, const cv::Rect2d& r) {
  const double size = std::sqrt(r.area());
  const int leaves = 14 + static_cast<int>(r.area() / (size * size * 0.02));
  for (int i = 0; i < std::min(leaves, 60); ++i) {
    const cv::Point2d c(r.x + rng.Uniform(0, r.width),
                        r.y + rng.Uniform(0, r.height));
    p.Fill(EllipsePoly(c, {0.22 * size, 0.08 * size}, rng.Uniform(0, 180)),
           Hsv(rng.Uniform(80, 150), rng.Uniform(0.4, 0.9),
               rng.Uniform(0.2, 0.7)));
  }
}

}  // namespace

void DrawOccluder(cv::Mat& frame, const cv::Rect2d& box,
                  const ViewConditions& view) {
  const double f = std::clamp(view.occlusion, 0.0, 0.9);
  if (f <= 0.0 || box.area() <= 0) return;
  Rng rng(MixSeed(view.seed, kOccluderSalt));
  const auto kind = static_cast<Occluder>(rng.Int(0, 2));
  // Cover a band of the box along one side: band length x band depth = f.
  // Arms are slender and reach far in; cartons and plants are broad.
  const double along = kind == Occluder::kArm
                           ? std::clamp(rng.Uniform(0.25, 0.45), f, 1.0)
                           : rng.Uniform(std::max(f, 0.6), 1.0);
  const double depth = std::min(1.0, f / along);
  const int side = rng.Int(0, 3);  // 0 left, 1 right, 2 top, 3 bottom
  const bool horizontal = side < 2;
  const double extent = horizontal ? box.width : box.height;
  const double span = horizontal ? box.height : box.width;
  const double start = rng.Uniform(0, 1.0 - along) * span;
  // The occluder reaches in from the frame edge on its side.
  const double cols = frame.cols, rows = frame.rows;
  cv::Rect2d r;
  cv::Point2d dir;
  if (side == 0)
    r = {0, box.y + start, box.x + depth * extent, along * span}, dir = {1, 0};
  if (side == 1) {
    r = {box.br().x - depth * extent, box.y + start,
         cols - box.br().x + depth * extent, along * span};
    dir = {-1, 0};
  }
  if (side == 2)
    r = {box.x + start, 0, along * span, box.y + depth * extent}, dir = {0, 1};
  if (side == 3) {
    r = {box.x + start, box.br().y - depth * extent, along * span,
         rows - box.br().y + depth * extent};
    dir = {0, -1};
  }
  Painter p(&frame, nullptr, {0, 0}, 1.0);
  if (kind == Occluder::kArm) {
    DrawArm(p, rng, r, dir);
  } else if (kind == Occluder::kPlant) {
    DrawPlant(p, rng, r);
  } else {  // a carton in front, with print on it
    const Color c =
        Hsv(rng.Uniform(0, 360), rng.Uniform(0.0, 0.7), rng.Uniform(0.2, 0.9));
    const Texture t{
        static_cast<Pattern>(rng.Int(0, static_cast<int>(Pattern::kCount) - 1)),
        Shade(c, 0.6), rng.Uniform(10, 30), rng.Uniform(0, 180)};
    p.Fill(RectPoly(r, 0.02 * std::min(r.width, r.height)),
           Surface{c, t, Shading::kTopLight}, rng.Next());
    p.Text(Word(rng),
           {r.x + 0.1 * r.width, r.y + 0.4 * r.height, 0.8 * r.width,
            0.2 * r.height},
           cv::FONT_HERSHEY_TRIPLEX, ContrastInk(c));
  }
}

}  // namespace iom::sim
