// Openings in a wall: door and window. Their frames stay put while the leaf
// or sash swings (or slides) to show what lies behind.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "robot/sim/render/objects.h"
#include "robot/sim/render/parts.h"
#include "robot/sim/render/rng.h"

namespace iom::sim {
namespace {

const Color kWhite(255, 255, 255);

// A raised panel: a slightly darker field with a bevelled edge.
void RaisedPanel(Painter& p, const cv::Rect2d& r, const Color& base) {
  p.Rect(r, Shade(base, 0.92));
  p.Line(r.tl(), {r.br().x, r.y}, 0.008, Shade(base, 0.62));
  p.Line(r.tl(), {r.x, r.br().y}, 0.008, Shade(base, 0.68));
  p.Line({r.x, r.br().y}, r.br(), 0.008, Shade(base, 1.25));
  p.Line({r.br().x, r.y}, r.br(), 0.008, Shade(base, 1.2));
}

void DoorPanels(Painter& p, const Appearance& a, const cv::Rect2d& leaf) {
  const double m = 0.06;
  const double inner_w = leaf.width - 2 * m;
  auto grid = [&](int cols, int rows, double y0, double y1) {
    const double cw = (inner_w - (cols - 1) * m) / cols;
    const double rh = (y1 - y0 - (rows - 1) * m) / rows;
    for (int c = 0; c < cols; ++c) {
      for (int r = 0; r < rows; ++r) {
        RaisedPanel(p, {leaf.x + m + c * (cw + m), y0 + r * (rh + m), cw, rh},
                    a.body);
      }
    }
  };
  switch (a.body_variant) {
    case 1:
      grid(1, 2, leaf.y + m, leaf.br().y - m);
      break;
    case 2:
      grid(2, 2, leaf.y + m, leaf.br().y - m);
      break;
    case 3:
      grid(2, 3, leaf.y + m, leaf.br().y - m);
      break;
    case 4: {  // glazed upper half with glazing bars
      const cv::Rect2d glass(leaf.x + m, leaf.y + m, inner_w, 0.38);
      p.Rect(glass, Mix(a.glass, kWhite, 0.35));
      p.Fill(Poly{{glass.x + 0.05, glass.br().y},
                  {glass.x + 0.12, glass.br().y},
                  {glass.x + 0.25, glass.y},
                  {glass.x + 0.18, glass.y}},
             Mix(a.glass, kWhite, 0.6));
      p.Line({glass.x + glass.width / 2, glass.y},
             {glass.x + glass.width / 2, glass.br().y}, 0.02, a.body);
      p.Line({glass.x, glass.y + glass.height / 2},
             {glass.br().x, glass.y + glass.height / 2}, 0.02, a.body);
      grid(1, 1, leaf.y + 0.5, leaf.br().y - m);
      break;
    }
    case 5:
      for (int i = 1; i < 9; ++i) {
        p.Line({leaf.x + m, leaf.y + i * 0.11},
               {leaf.br().x - m, leaf.y + i * 0.11}, 0.007,
               Shade(a.body, 0.65));
      }
      break;
    default:
      break;
  }
}

void DoorLeaf(Painter& p, const Appearance& a, const cv::Rect2d& leaf,
              const RenderState& s) {
  p.Fill(RectPoly(leaf), Surface{a.body, a.body_texture, Shading::kFlat},
         a.detail_seed);
  DoorPanels(p, a, leaf);
  p.Rect({leaf.x, leaf.br().y - 0.09, leaf.width, 0.09}, a.trim);  // kick plate
  // A sign at eye level: room name or number plaque.
  DrawLabel(p, a.label, {leaf.x + 0.1, leaf.y + 0.16, leaf.width - 0.2, 0.12});
  DrawLogo(p, a.logo, {leaf.x + leaf.width * a.logo.pos.x, leaf.y + 0.36}, 0.07,
           a.body);
  const double hx = a.hinge_left ? leaf.br().x - 0.07 : leaf.x + 0.07;
  const double hy = leaf.y + a.split;
  // A lever points away from the hinge; clockwise drops its free end.
  const double rest = a.hinge_left ? 180.0 : 0.0;
  DrawHandle(p, a.handle, {hx, hy}, 0.16 * a.handle_size, true, a.accent,
             rest + s.turn * 360.0);
  DrawKeyhole(p, {hx, hy + 0.09}, 0.035, a.accent, s.released);
  DrawMarks(p, a);
}

// What the window looks out on: the instance's own sky, trees and houses.
void OutsideView(Painter& p, const Appearance& a, const cv::Rect2d& r) {
  Rng rng(a.detail_seed ^ 0x5c3);
  const Color sky = Hsv(rng.Uniform(195, 225), rng.Uniform(0.25, 0.6),
                        rng.Uniform(0.75, 0.95));
  p.Fill(RectPoly(r), Surface{sky, {}, Shading::kTopLight}, 0);
  for (int i = rng.Int(1, 4); i > 0; --i) {
    const cv::Point2d c(r.x + rng.Uniform(0, r.width),
                        r.y + rng.Uniform(0.05, 0.35) * r.height);
    for (int k = 0; k < 3; ++k) {
      p.Fill(EllipsePoly(c + cv::Point2d(k * 0.06, rng.Symmetric(0.02)),
                         {0.07, 0.035}),
             Mix(sky, kWhite, 0.8));
    }
  }
  const double ground = r.y + rng.Uniform(0.55, 0.8) * r.height;
  for (int i = rng.Int(2, 6); i > 0; --i) {
    const double x = r.x + rng.Uniform(0, r.width),
                 hw = rng.Uniform(0.06, 0.18);
    const double h = rng.Uniform(0.12, 0.35);
    if (rng.Chance(0.5)) {  // a tree
      p.Rect({x - 0.01, ground - h * 0.4, 0.02, h * 0.4}, Color(40, 60, 90));
      p.Fill(EllipsePoly({x, ground - h * 0.6}, {hw * 0.6, h * 0.4}),
             Hsv(rng.Uniform(90, 140), rng.Uniform(0.4, 0.8),
                 rng.Uniform(0.3, 0.6)));
    } else {  // a house
      const Color wall =
          Hsv(rng.Uniform(0, 60), rng.Uniform(0.1, 0.5), rng.Uniform(0.5, 0.9));
      p.Rect({x - hw, ground - h, 2 * hw, h}, wall);
      p.Fill(Poly{{x - hw * 1.1, ground - h},
                  {x + hw * 1.1, ground - h},
                  {x, ground - h * 1.5}},
             Hsv(rng.Uniform(0, 30), 0.6, 0.45));
      p.Rect({x - hw * 0.4, ground - h * 0.7, hw * 0.3, h * 0.25},
             Color(70, 60, 40));
    }
  }
  p.Rect(
      {r.x, ground, r.width, r.br().y - ground},
      Hsv(rng.Uniform(70, 120), rng.Uniform(0.3, 0.6), rng.Uniform(0.35, 0.6)));
}

// A sash: frame, glazing bars, glass tint or reflections, handle.
void Sash(Painter& p, const Appearance& a, const cv::Rect2d& r, bool glazed,
          bool handle_right, const RenderState* s) {
  const double f = 0.045;
  if (glazed) {  // seen at an angle the glass reflects instead of showing
                 // through
    p.Fill(RectPoly(r),
           Surface{Mix(a.glass, kWhite, 0.45), {}, Shading::kTopLight}, 0);
  }
  p.Fill(Poly{{r.x + 0.1, r.br().y},
              {r.x + 0.16, r.br().y},
              {r.x + 0.36, r.y},
              {r.x + 0.3, r.y}},
         Mix(a.glass, kWhite, 0.7));
  const int cols = a.part_count >= 2 ? 2 : 1, rows = a.part_count >= 3 ? 2 : 1;
  for (int c = 1; c < cols; ++c) {
    p.Line({r.x + r.width * c / cols, r.y},
           {r.x + r.width * c / cols, r.br().y}, 0.02, a.body);
  }
  for (int k = 1; k < rows; ++k) {
    p.Line({r.x, r.y + r.height * k / rows},
           {r.br().x, r.y + r.height * k / rows}, 0.02, a.body);
  }
  for (const Poly& side : {RectPoly({r.x, r.y, r.width, f}),
                           RectPoly({r.x, r.br().y - f, r.width, f}),
                           RectPoly({r.x, r.y, f, r.height}),
                           RectPoly({r.br().x - f, r.y, f, r.height})}) {
    p.Fill(side, Surface{a.body, {}, Shading::kTopLight}, 0);
  }
  if (s != nullptr) {
    const double hx = handle_right ? r.br().x - f / 2 : r.x + f / 2;
    DrawHandle(p, a.handle, {hx, r.y + r.height / 2}, 0.12 * a.handle_size,
               true, a.accent, 90.0 + s->turn * 360.0);
  }
}

}  // namespace

void DrawDoor(Painter& p, const Appearance& a, const RenderState& s) {
  const double w = a.aspect;
  p.Fill(RectPoly({-0.07, -0.06, w + 0.14, 1.06}),
         Surface{a.trim, {}, Shading::kTopLight}, 0);
  const cv::Rect2d leaf(0, 0, w, 1);
  if (s.open > 0) {  // the dim room behind
    p.Rect(leaf, Color(45, 45, 50));
    p.Fill(Poly{{0, 1}, {w * 0.2, 0.8}, {w * 0.8, 0.8}, {w, 1}},
           Color(70, 80, 90));
  }
  DrawSwing(p, leaf, a.hinge_left, s.open, Shade(a.body, 0.8),
            [&](Painter& q) { DoorLeaf(q, a, leaf, s); });
}

void DrawWindow(Painter& p, const Appearance& a, const RenderState& s) {
  const double w = a.aspect, f = 0.06;
  Rng rng(a.detail_seed);
  const bool curtains = rng.Chance(0.6);
  p.Fill(RectPoly({0, 0, w, 1}), Surface{a.body, {}, Shading::kTopLight}, 0);
  const cv::Rect2d opening(f, f, w - 2 * f, 1 - 2 * f);
  OutsideView(p, a, opening);
  if (a.body_variant == 2) {  // sliding sash: the lower one rises
    const double mid = opening.y + opening.height * a.split;
    Sash(p, a, {opening.x, opening.y, opening.width, mid - opening.y}, false,
         true, nullptr);
    const double rise = s.open * (mid - opening.y) * 0.9;
    Sash(p, a, {opening.x, mid - rise, opening.width, opening.br().y - mid},
         false, true, &s);
  } else {
    const bool pair = a.body_variant == 1;
    const double split_x =
        pair ? opening.x + opening.width * a.split : opening.x;
    if (pair)
      Sash(p, a, {opening.x, opening.y, split_x - opening.x, opening.height},
           false, true, nullptr);
    const cv::Rect2d moving(split_x, opening.y, opening.br().x - split_x,
                            opening.height);
    const bool hinge_left = pair ? false : a.hinge_left;
    DrawSwing(
        p, moving, hinge_left, s.open, Shade(a.body, 0.8),
        [&](Painter& q) { Sash(q, a, moving, s.open > 0, hinge_left, &s); });
  }
  p.Rect({-0.05, 0.97, w + 0.1, 0.06}, a.trim, 0.01);  // sill
  DrawLabel(p, a.label, {0.1 * w, 0.975, 0.8 * w, 0.05}, a.trim);
  DrawLogo(p, a.logo, {opening.x + 0.08, opening.br().y - 0.08}, 0.08, a.body);
  if (curtains) {  // fabric on both sides, with folds
    for (double x0 : {-0.16, w - 0.12}) {
      const cv::Rect2d c(x0, -0.08, 0.28, 1.02);
      p.Fill(RectPoly(c), Surface{a.panel, a.panel_texture, Shading::kFlat},
             a.detail_seed + 7);
      for (int i = 1; i < 4; ++i) {
        p.Line({c.x + c.width * i / 4, c.y}, {c.x + c.width * i / 4, c.br().y},
               0.03, Shade(a.panel, 0.75));
      }
    }
    p.Rect({-0.2, -0.11, w + 0.4, 0.03}, Shade(a.trim, 0.7), 0.01);
  }
  DrawMarks(p, a);
}

}  // namespace iom::sim
