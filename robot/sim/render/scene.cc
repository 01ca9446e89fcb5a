#include "robot/sim/render/scene.h"

#include <algorithm>
#include <array>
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

Color ItemColor(Rng& rng) {
  return Hsv(rng.Uniform(0, 360), rng.Uniform(0.2, 0.9),
             rng.Uniform(0.25, 0.95));
}

Pattern AnyPattern(Rng& rng, int first) {
  return static_cast<Pattern>(
      rng.Int(first, static_cast<int>(Pattern::kCount) - 1));
}

// Where a clutter item goes, in frame heights: its left edge, the line its
// base stands on, its size, and the top of the wall area behind it.
struct Spot {
  double x, base, size, wall_bottom;
};

void DrawCarton(Painter& p, Rng& rng, const Spot& at) {
  const double s = at.size;
  const Color c = ItemColor(rng);
  const cv::Rect2d front(at.x, at.base - s, s * rng.Uniform(0.8, 1.6), s);
  DrawBox(p, front, 0.3 * s, Surface{c, {}, Shading::kFlat}, 0);
  p.Text(Word(rng),
         {front.x + 0.1 * s, front.y + 0.3 * s, front.width - 0.2 * s, 0.3 * s},
         cv::FONT_HERSHEY_DUPLEX, ContrastInk(c));
}

void DrawMug(Painter& p, Rng& rng, const Spot& at) {
  const double s = at.size, x = at.x;
  const Color c = ItemColor(rng);
  p.Outline(
      EllipsePoly({x + 0.55 * s, at.base - 0.45 * s}, {0.18 * s, 0.2 * s}),
      0.06 * s, c);
  p.Fill(RectPoly({x, at.base - 0.8 * s, 0.55 * s, 0.8 * s}, 0.05 * s),
         Surface{c, {}, Shading::kCylinder}, 0);
}

void DrawBooks(Painter& p, Rng& rng, const Spot& at) {
  double y = at.base;
  for (int i = rng.Int(2, 5); i > 0; --i) {
    const double h = rng.Uniform(0.15, 0.3) * at.size;
    const double w = rng.Uniform(0.9, 1.5) * at.size;
    const double x = at.x + rng.Symmetric(0.1 * at.size);
    const Color b = ItemColor(rng);
    p.Rect({x, y - h, w, h}, b, 0.01 * at.size);
    p.Line({x + 0.1 * w, y - h / 2}, {x + 0.6 * w, y - h / 2}, 0.02 * at.size,
           ContrastInk(b));
    y -= h;
  }
}

void DrawPicture(Painter& p, Rng& rng, const Spot& at) {
  const double s = at.size;
  const double top =
      rng.Uniform(0.02, std::max(0.03, at.wall_bottom - 1.6 * s));
  const cv::Rect2d frame(at.x, top, 1.3 * s, s);
  p.Rect(frame, Shade(ItemColor(rng), 0.5));
  const Texture art{AnyPattern(rng, 1), RoomColor(rng), rng.Uniform(0.01, 0.04),
                    rng.Uniform(0, 180)};
  p.Fill(RectPoly({frame.x + 0.08 * s, frame.y + 0.08 * s,
                   frame.width - 0.16 * s, frame.height - 0.16 * s}),
         Surface{RoomColor(rng), art, Shading::kFlat}, rng.Next());
}

void DrawPottedPlant(Painter& p, Rng& rng, const Spot& at) {
  const double s = at.size, x = at.x, base = at.base;
  p.Fill(Poly{{x, base - 0.4 * s},
              {x + 0.5 * s, base - 0.4 * s},
              {x + 0.42 * s, base},
              {x + 0.08 * s, base}},
         Surface{ItemColor(rng), {}, Shading::kCylinder}, 0);
  for (int i = 0; i < 7; ++i) {
    const Color leaf = Hsv(rng.Uniform(80, 140), rng.Uniform(0.4, 0.9),
                           rng.Uniform(0.25, 0.65));
    const cv::Point2d c(x + 0.25 * s + rng.Symmetric(0.35 * s),
                        base - 0.4 * s - rng.Uniform(0.1, 0.6) * s);
    p.Fill(EllipsePoly(c, {0.22 * s, 0.07 * s}, rng.Uniform(0, 180)), leaf);
  }
}

void DrawBall(Painter& p, Rng& rng, const Spot& at) {
  const double r = 0.35 * at.size;
  const Color c = ItemColor(rng);
  p.Fill(EllipsePoly({at.x, at.base - r}, {r, r}),
         Surface{c, {}, Shading::kSphere}, 0);
  p.Line({at.x - r, at.base - r}, {at.x + r, at.base - r}, 0.1 * r,
         ContrastInk(c));
}

// Things found in a room, one of which each clutter item is.
using ItemFn = void (*)(Painter&, Rng&, const Spot&);
constexpr std::array<ItemFn, 6> kItems = {
    DrawCarton, DrawMug, DrawBooks, DrawPicture, DrawPottedPlant, DrawBall};

// The wall, with a faint wallpaper pattern, down to `floor`; the floor
// below it.
void DrawRoom(Painter& p, Rng& rng, double width, double floor, double v) {
  const Color wall = Mix(kBackdrop, RoomColor(rng), v);
  const Color ground = Mix(Shade(kBackdrop, 0.85), RoomColor(rng), v);
  const Texture paper{AnyPattern(rng, 0), Mix(wall, RoomColor(rng), 0.25 * v),
                      rng.Uniform(0.03, 0.1), rng.Uniform(0, 180)};
  const Texture boards{rng.Chance(0.5) ? Pattern::kWood : Pattern::kChecker,
                       Mix(ground, Shade(ground, 0.6), v),
                       rng.Uniform(0.04, 0.12), 0.0};
  p.Fill(RectPoly({0, 0, width, floor}), Surface{wall, paper, Shading::kFlat},
         rng.Next());
  p.Fill(RectPoly({0, floor, width, 1.0 - floor}),
         Surface{ground, boards, Shading::kFlat}, rng.Next());
  p.Rect({0, floor - 0.01, width, 0.015}, Shade(wall, 0.75));  // skirting
}

// A kitchen counter whose top holds the object's base at `base`: the top
// seen slightly from above, its front edge, cupboard doors below.
void DrawCounter(Painter& p, Rng& rng, double width, double base, double v) {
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
}

}  // namespace

cv::Mat RenderBackground(const ViewConditions& view, cv::Size size,
                         Support support, double base_y) {
  cv::Mat frame(size, CV_8UC3, kBackdrop);
  const double v = std::clamp(view.background, 0.0, 1.0);
  if (v <= 0.0 && view.clutter <= 0) return frame;
  Rng rng(MixSeed(view.seed, kBackgroundSalt));
  // Frame heights as model units: the scene scales with the frame.
  Painter p(&frame, nullptr, {0, 0}, size.height);
  const double width = static_cast<double>(size.width) / size.height;
  const double base = base_y / size.height;
  double floor = rng.Uniform(0.55, 0.8);
  if (support == Support::kFloor) floor = std::clamp(base - 0.03, 0.2, 0.97);
  // A window sits in the wall, some way above the floor.
  if (support == Support::kNone)
    floor = std::max(floor, base + rng.Uniform(0.05, 0.2));
  DrawRoom(p, rng, width, floor, v);
  double stand_lo = floor + 0.02, stand_hi = 1.05;  // where clutter stands
  if (support == Support::kTable && base < 0.97) {
    DrawCounter(p, rng, width, base, v);
    stand_lo = base - 0.05;
    stand_hi = base + 0.05;
  }
  for (int i = 0; i < view.clutter; ++i) {
    const ItemFn item = rng.Pick(kItems);
    const Spot at{rng.Uniform(-0.05, width + 0.05),
                  rng.Uniform(stand_lo, stand_hi), rng.Uniform(0.07, 0.2),
                  stand_lo};
    item(p, rng, at);
  }
  return frame;
}

namespace {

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
  // Gripper fingers at the tip, then the forearm tube, then the wrist.
  for (double side : {-0.3, 0.3}) {
    const cv::Point2d c = tip - dir * (0.2 * thick) + across * (side * thick);
    const cv::Size2d half = horizontal ? cv::Size2d(0.2 * thick, 0.09 * thick)
                                       : cv::Size2d(0.09 * thick, 0.2 * thick);
    p.Rect(
        {c.x - half.width, c.y - half.height, 2 * half.width, 2 * half.height},
        Color(40, 40, 45), 0.05 * thick);
  }
  const double start = 0.35 * thick;  // the tube stops short of the fingers
  const cv::Rect2d tube =
      horizontal ? cv::Rect2d(dir.x > 0 ? r.x : r.x + start, r.y + 0.15 * thick,
                              len - start, 0.7 * thick)
                 : cv::Rect2d(r.x + 0.15 * thick, dir.y > 0 ? r.y : r.y + start,
                              0.7 * thick, len - start);
  p.Fill(RectPoly(tube, 0.2 * thick),
         Surface{metal, {}, horizontal ? Shading::kTube : Shading::kCylinder},
         0);
  const cv::Point2d wrist = tip - dir * (0.45 * thick);
  p.Fill(EllipsePoly(wrist, {0.42 * thick, 0.42 * thick}),
         Surface{Shade(metal, 0.7), {}, Shading::kSphere}, 0);
  p.Circle(wrist, 0.15 * thick, Hsv(rng.Uniform(0, 360), 0.7, 0.9));  // LED
}

void DrawLeaves(Painter& p, Rng& rng, const cv::Rect2d& r) {
  const double size = std::sqrt(r.area());
  for (int i = 0; i < 60; ++i) {
    const cv::Point2d c(r.x + rng.Uniform(0, r.width),
                        r.y + rng.Uniform(0, r.height));
    p.Fill(EllipsePoly(c, {0.22 * size, 0.08 * size}, rng.Uniform(0, 180)),
           Hsv(rng.Uniform(80, 150), rng.Uniform(0.4, 0.9),
               rng.Uniform(0.2, 0.7)));
  }
}

void DrawFrontCarton(Painter& p, Rng& rng, const cv::Rect2d& r) {
  const Color c =
      Hsv(rng.Uniform(0, 360), rng.Uniform(0.0, 0.7), rng.Uniform(0.2, 0.9));
  const Texture print{AnyPattern(rng, 0), Shade(c, 0.6), rng.Uniform(10, 30),
                      rng.Uniform(0, 180)};
  p.Fill(RectPoly(r, 0.02 * std::min(r.width, r.height)),
         Surface{c, print, Shading::kTopLight}, rng.Next());
  p.Text(Word(rng),
         {r.x + 0.1 * r.width, r.y + 0.4 * r.height, 0.8 * r.width,
          0.2 * r.height},
         cv::FONT_HERSHEY_TRIPLEX, ContrastInk(c));
}

// The occluder's rectangle: a band over `fraction` of the box, entering
// from one side and reaching back to the frame edge. `along` is the band's
// share of the box side it enters from. Sets `dir` to the direction it
// points in.
cv::Rect2d OccluderBand(Rng& rng, const cv::Rect2d& box, cv::Size frame,
                        double fraction, double along, cv::Point2d* dir) {
  const double depth = std::min(1.0, fraction / along);
  const int side = rng.Int(0, 3);  // left, right, top, bottom
  const bool horizontal = side < 2;
  const double extent = horizontal ? box.width : box.height;
  const double span = horizontal ? box.height : box.width;
  const double start = rng.Uniform(0, 1.0 - along) * span;
  const double reach = depth * extent;
  switch (side) {
    case 0:
      *dir = {1, 0};
      return {0, box.y + start, box.x + reach, along * span};
    case 1:
      *dir = {-1, 0};
      return {box.br().x - reach, box.y + start,
              frame.width - box.br().x + reach, along * span};
    case 2:
      *dir = {0, 1};
      return {box.x + start, 0, along * span, box.y + reach};
    default:
      *dir = {0, -1};
      return {box.x + start, box.br().y - reach, along * span,
              frame.height - box.br().y + reach};
  }
}

}  // namespace

void DrawOccluder(cv::Mat& frame, const cv::Rect2d& box,
                  const ViewConditions& view) {
  const double f = std::clamp(view.occlusion, 0.0, 0.9);
  if (f <= 0.0 || box.area() <= 0) return;
  Rng rng(MixSeed(view.seed, kOccluderSalt));
  const int kind = rng.Int(0, 2);  // arm, carton, plant
  // Arms are slender and reach far in; cartons and plants are broad.
  const double along = kind == 0 ? std::clamp(rng.Uniform(0.25, 0.45), f, 1.0)
                                 : rng.Uniform(std::max(f, 0.6), 1.0);
  cv::Point2d dir;
  const cv::Rect2d r = OccluderBand(rng, box, frame.size(), f, along, &dir);
  Painter p(&frame, nullptr, {0, 0}, 1.0);
  if (kind == 0) {
    DrawArm(p, rng, r, dir);
  } else if (kind == 1) {
    DrawFrontCarton(p, rng, r);
  } else {
    DrawLeaves(p, rng, r);
  }
}

}  // namespace iom::sim
