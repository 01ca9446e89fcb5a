#include "robot/sim/render/parts.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>

#include "robot/sim/render/scratch.h"

namespace iom::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

cv::Point2d Rotate(cv::Point2d v, double deg) {
  const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
  return {v.x * c - v.y * s, v.x * s + v.y * c};
}

Poly StarPoly(cv::Point2d c, double r, int points, double inner) {
  Poly out;
  for (int i = 0; i < 2 * points; ++i) {
    const double a = (-90.0 + 180.0 * i / points) * kDeg;
    const double rr = i % 2 == 0 ? r : r * inner;
    out.push_back(c + cv::Point2d(std::cos(a), std::sin(a)) * rr);
  }
  return out;
}

void DrawBarHandle(Painter& p, cv::Point2d c, double size, bool vertical,
                   const Color& color) {
  const cv::Point2d axis = vertical ? cv::Point2d(0, 1) : cv::Point2d(1, 0);
  const double w = 0.09 * size;
  for (double t : {-0.38, 0.38}) {  // stand-offs
    p.Circle(c + axis * (t * size), w * 0.8, Shade(color, 0.6));
  }
  const cv::Rect2d bar = vertical
                             ? cv::Rect2d(c.x - w / 2, c.y - size / 2, w, size)
                             : cv::Rect2d(c.x - size / 2, c.y - w / 2, size, w);
  p.Fill(RectPoly(bar, w / 2),
         Surface{color, {}, vertical ? Shading::kCylinder : Shading::kTopLight},
         0);
}

void DrawLever(Painter& p, cv::Point2d c, double size, const Color& color,
               double turn_deg) {
  p.Circle(c, 0.16 * size, Shade(color, 0.75));
  p.Circle(c, 0.1 * size, color);
  // The lever points away from the hinge; turning swings it about the rose.
  const Poly arm = RectPoly(
      {c.x - 0.05 * size, c.y - 0.055 * size, 0.95 * size, 0.11 * size},
      0.05 * size);
  p.Fill(Transformed(arm, c, turn_deg), Surface{color, {}, Shading::kTopLight},
         0);
}

void DrawKnob(Painter& p, cv::Point2d c, double size, const Color& color,
              double turn_deg) {
  const double r = size / 2;
  p.Circle(c + cv::Point2d(0.04 * r, 0.06 * r), r * 1.05, Shade(color, 0.45));
  p.Fill(EllipsePoly(c, {r, r}), Surface{color, {}, Shading::kSphere}, 0);
  // An indicator notch shows how far the knob has turned.
  const cv::Point2d tip = c + Rotate({0, -0.8 * r}, turn_deg);
  p.Line(c + Rotate({0, -0.35 * r}, turn_deg), tip, 0.14 * r,
         ContrastInk(color));
}

void DrawTBar(Painter& p, cv::Point2d c, double size, const Color& color,
              double turn_deg) {
  p.Circle(c, 0.2 * size, Shade(color, 0.7));
  const Poly bar = RectPoly(
      {c.x - size / 2, c.y - 0.07 * size, size, 0.14 * size}, 0.07 * size);
  p.Fill(Transformed(bar, c, turn_deg), Surface{color, {}, Shading::kTopLight},
         0);
  p.Circle(c, 0.12 * size, color);
}

}  // namespace

void DrawHandle(Painter& p, HandleStyle style, cv::Point2d centre, double size,
                bool vertical, const Color& color, double turn_deg) {
  switch (style) {
    case HandleStyle::kBar:
      DrawBarHandle(p, centre, size, vertical, color);
      break;
    case HandleStyle::kLever:
      DrawLever(p, centre, size * 0.7, color, turn_deg);
      break;
    case HandleStyle::kKnob:
      DrawKnob(p, centre, size * 0.35, color, turn_deg);
      break;
    case HandleStyle::kRecessed: {
      const cv::Rect2d r =
          vertical ? cv::Rect2d(centre.x - 0.06 * size, centre.y - size / 2,
                                0.12 * size, size)
                   : cv::Rect2d(centre.x - size / 2, centre.y - 0.06 * size,
                                size, 0.12 * size);
      p.Rect(r, Shade(color, 0.35), 0.05 * size);
      p.Line(r.tl(),
             vertical ? cv::Point2d(r.x, r.br().y) : cv::Point2d(r.br().x, r.y),
             0.02 * size, Shade(color, 1.3));
      break;
    }
    case HandleStyle::kRing: {
      p.Circle(centre - cv::Point2d(0, 0.12 * size), 0.08 * size,
               Shade(color, 0.7));
      p.Outline(EllipsePoly(centre + cv::Point2d(0, 0.08 * size),
                            {0.2 * size, 0.2 * size}, turn_deg),
                0.05 * size, color);
      break;
    }
    case HandleStyle::kTBar:
      DrawTBar(p, centre, size * 0.6, color, turn_deg);
      break;
    case HandleStyle::kButton:
    case HandleStyle::kCount:
      p.Rect({centre.x - 0.25 * size, centre.y - 0.1 * size, 0.5 * size,
              0.2 * size},
             Shade(color, 0.6), 0.05 * size);
      p.Rect({centre.x - 0.22 * size, centre.y - 0.08 * size, 0.44 * size,
              0.16 * size},
             color, 0.05 * size);
      break;
  }
}

Color InkOn(const Label& label, const Color& surface) {
  return std::fabs(Luma(label.ink) - Luma(surface)) > 60 ? label.ink
                                                         : ContrastInk(surface);
}

void DrawLabel(Painter& p, const Label& label, const cv::Rect2d& area,
               std::optional<Color> printed_on) {
  const double w = std::min(area.width, area.width * 0.8 * label.size);
  const double h = std::min(area.height, area.height * 0.8 * label.size);
  const double cx = std::clamp(area.x + label.pos.x * area.width,
                               area.x + w / 2, area.br().x - w / 2);
  const double cy = std::clamp(area.y + label.pos.y * area.height,
                               area.y + h / 2, area.br().y - h / 2);
  const cv::Rect2d box(cx - w / 2, cy - h / 2, w, h);
  if (!printed_on) p.Rect(box, label.background, 0.08 * std::min(w, h));
  const Color ink = InkOn(label, printed_on.value_or(label.background));
  const double pad = 0.06 * std::min(w, h);
  p.Text(label.brand, {box.x + pad, box.y + pad, w - 2 * pad, h * 0.58 - pad},
         label.font, ink);
  p.Text(label.model,
         {box.x + w * 0.2, box.y + h * 0.64, w * 0.6, h * 0.28 - pad},
         cv::FONT_HERSHEY_SIMPLEX, ink);
}

namespace {

// The logos that are one filled polygon; empty for the others.
Poly LogoOutline(LogoShape shape, cv::Point2d c, double r) {
  switch (shape) {
    case LogoShape::kTriangle:
      return {c + cv::Point2d(0, -r), c + cv::Point2d(0.87 * r, 0.5 * r),
              c + cv::Point2d(-0.87 * r, 0.5 * r)};
    case LogoShape::kStar:
      return StarPoly(c, r, 5, 0.42);
    case LogoShape::kDiamond:
      return StarPoly(c, r, 2, 0.55);
    case LogoShape::kHexagon:
      return EllipsePoly(c, {r, r}, 30, 6);
    case LogoShape::kBolt:
      return {c + cv::Point2d(0.2 * r, -r),
              c + cv::Point2d(-0.55 * r, 0.15 * r),
              c + cv::Point2d(-0.05 * r, 0.1 * r),
              c + cv::Point2d(-0.25 * r, r),
              c + cv::Point2d(0.55 * r, -0.2 * r),
              c + cv::Point2d(0.05 * r, -0.15 * r)};
    default:
      return {};
  }
}

}  // namespace

void DrawLogo(Painter& p, const Logo& logo, cv::Point2d c, double size,
              const Color& ground) {
  const double r = size / 2 * logo.size;
  const Color& col = logo.color;
  const Poly outline = LogoOutline(logo.shape, c, r);
  if (!outline.empty()) p.Fill(outline, col);
  // Cut-outs, rings and the shapes made of several strokes.
  switch (logo.shape) {
    case LogoShape::kCircle:
      p.Circle(c, r, col);
      p.Circle(c, r * 0.55, ground);
      p.Circle(c, r * 0.3, col);
      break;
    case LogoShape::kTriangle:
      p.Fill(Poly{c + cv::Point2d(0, -0.35 * r),
                  c + cv::Point2d(0.3 * r, 0.18 * r),
                  c + cv::Point2d(-0.3 * r, 0.18 * r)},
             ground);
      break;
    case LogoShape::kDiamond:
      p.Outline(StarPoly(c, r * 1.2, 2, 0.55), 0.06 * r, col);
      break;
    case LogoShape::kChevron:
      for (double dy : {-0.45, 0.15}) {
        p.Outline(
            {c + cv::Point2d(-r, (dy + 0.4) * r), c + cv::Point2d(0, dy * r),
             c + cv::Point2d(r, (dy + 0.4) * r)},
            0.22 * r, col, false);
      }
      break;
    case LogoShape::kRings:
      for (double k : {1.0, 0.68, 0.36}) {
        p.Outline(EllipsePoly(c, {r * k, r * k}), 0.12 * r, col);
      }
      break;
    case LogoShape::kCrescent:
      p.Circle(c, r, col);
      p.Circle(c + cv::Point2d(0.38 * r, -0.2 * r), 0.8 * r, ground);
      break;
    case LogoShape::kCross:
      p.Rect({c.x - r, c.y - 0.3 * r, 2 * r, 0.6 * r}, col);
      p.Rect({c.x - 0.3 * r, c.y - r, 0.6 * r, 2 * r}, col);
      break;
    case LogoShape::kHexagon:
      p.Fill(EllipsePoly(c, {0.5 * r, 0.5 * r}, 0, 6), ground);
      break;
    default:
      break;
  }
}

void DrawMarks(Painter& p, const Appearance& a) {
  for (const Mark& m : a.marks) {
    const cv::Point2d c(m.pos.x * a.aspect, m.pos.y);
    switch (m.kind) {
      case Mark::kSticker:
        p.Fill(Transformed(RectPoly({c.x - m.size, c.y - m.size * 0.6,
                                     2 * m.size, 1.2 * m.size},
                                    0.1 * m.size),
                           c, m.angle_deg),
               m.color);
        p.Text(std::to_string(static_cast<int>(m.pos.x * 90) + 10),
               {c.x - 0.8 * m.size, c.y - 0.45 * m.size, 1.6 * m.size,
                0.9 * m.size},
               cv::FONT_HERSHEY_SIMPLEX, ContrastInk(m.color));
        break;
      case Mark::kScuff:
        p.Fill(EllipsePoly(c, {m.size, m.size * 0.45}, m.angle_deg), m.color);
        break;
      case Mark::kScratch: {
        const cv::Point2d d = Rotate({m.size * 1.5, 0}, m.angle_deg);
        p.Line(c - d, c + d, 0.006, m.color);
        p.Line(c - d * 0.6 + cv::Point2d(0, 0.008), c + d * 0.4, 0.004,
               m.color);
        break;
      }
    }
  }
}

void DrawBox(Painter& p, const cv::Rect2d& f, double depth,
             const Surface& surface, uint64_t seed, double radius) {
  const cv::Point2d back(depth * 0.7, -depth * 0.5);
  p.Fill(Poly{f.tl(), f.tl() + back, cv::Point2d(f.br().x, f.y) + back,
              cv::Point2d(f.br().x, f.y)},
         Shade(surface.color, 1.15));
  p.Fill(Poly{cv::Point2d(f.br().x, f.y), cv::Point2d(f.br().x, f.y) + back,
              f.br() + back, f.br()},
         Shade(surface.color, 0.7));
  p.Fill(RectPoly(f, radius), surface, seed);
}

void DrawCavity(Painter& p, const cv::Rect2d& r, const Color& lining) {
  p.Rect(r, Shade(lining, 0.55));
  const double inset = 0.16 * std::min(r.width, r.height);
  const cv::Rect2d back(r.x + inset, r.y + inset, r.width - 2 * inset,
                        r.height - 2 * inset);
  // Floor lit from the opening, side walls in between, back wall darkest.
  p.Fill(Poly{{r.x, r.br().y}, {back.x, back.br().y}, back.br(), r.br()},
         Shade(lining, 0.85));
  p.Fill(Poly{r.tl(), back.tl(), {back.x, back.br().y}, {r.x, r.br().y}},
         Shade(lining, 0.45));
  p.Rect(back, Shade(lining, 0.3));
}

void DrawSwing(Painter& p, const cv::Rect2d& leaf, bool hinge_left, double open,
               const Color& back, const std::function<void(Painter&)>& front) {
  if (open <= 1e-3) {
    front(p);
    return;
  }
  const double theta = std::min(open, 1.0) * 105.0 * kDeg;
  const double hinge = hinge_left ? leaf.x : leaf.br().x;
  const double dir = hinge_left ? 1.0 : -1.0;
  const cv::Point2d eye = (leaf.tl() + leaf.br()) * 0.5;
  constexpr double kDistance = 2.5;  // viewer distance in body heights
  // Rotates a point of the closed leaf about the hinge and projects it.
  auto project = [&](cv::Point2d q) {
    const double d = q.x - hinge;
    const double z = -d * dir * std::sin(theta);
    const cv::Point2d rotated(hinge + d * std::cos(theta), q.y);
    return eye + (rotated - eye) * (kDistance / (kDistance + z));
  };
  const double m = 0.1 * leaf.height;  // room for parts standing proud
  const cv::Rect2d area(leaf.x - m, leaf.y - m, leaf.width + 2 * m,
                        leaf.height + 2 * m);
  const std::array<cv::Point2d, 4> quad = {
      project(area.tl()), project({area.br().x, area.y}), project(area.br()),
      project({area.x, area.br().y})};
  if (std::cos(theta) > 0.02) {
    const double u = p.unit_px();
    const cv::Size size(static_cast<int>(area.width * u) + 1,
                        static_cast<int>(area.height * u) + 1);
    cv::Mat img = Scratch(Slot::kLeaf, size, CV_8UC3);
    cv::Mat mask = Scratch(Slot::kLeafMask, size, CV_8UC1);
    img.setTo(0);
    mask.setTo(0);
    Painter sub(&img, &mask, -area.tl() * u, u);
    front(sub);
    p.Paste(img, mask, quad);
  } else {
    p.Fill(Poly{project(leaf.tl()), project({leaf.br().x, leaf.y}),
                project(leaf.br()), project({leaf.x, leaf.br().y})},
           Surface{back, {}, Shading::kTopLight}, 0);
  }
}

void DrawDrawer(Painter& p, const cv::Rect2d& r, double open, const Color& side,
                const std::function<void(Painter&)>& front) {
  if (open <= 1e-3) {
    front(p);
    return;
  }
  DrawCavity(p, r, side);
  const double grow = 1.0 + 0.2 * open;
  const cv::Point2d c =
      (r.tl() + r.br()) * 0.5 + cv::Point2d(0, 0.4 * open * r.height);
  const cv::Rect2d out(c.x - r.width * grow / 2, c.y - r.height * grow / 2,
                       r.width * grow, r.height * grow);
  // Inner sides of the drawer box, between the opening and the moved front.
  p.Fill(Poly{r.tl(), {r.br().x, r.y}, {out.br().x, out.y}, out.tl()},
         Shade(side, 0.8));
  p.Fill(Poly{r.tl() + cv::Point2d(0.04 * r.width, 0),
              {r.br().x - 0.04 * r.width, r.y},
              {out.br().x - 0.05 * out.width, out.y},
              out.tl() + cv::Point2d(0.05 * out.width, 0)},
         Shade(side, 0.35));
  const double u = p.unit_px();
  const cv::Size size(static_cast<int>(r.width * u) + 1,
                      static_cast<int>(r.height * u) + 1);
  cv::Mat img = Scratch(Slot::kLeaf, size, CV_8UC3);
  cv::Mat mask = Scratch(Slot::kLeafMask, size, CV_8UC1);
  img.setTo(0);
  mask.setTo(0);
  Painter sub(&img, &mask, -r.tl() * u, u);
  front(sub);
  p.Paste(img, mask,
          {out.tl(), cv::Point2d(out.br().x, out.y), out.br(),
           cv::Point2d(out.x, out.br().y)});
}

void DrawDial(Painter& p, cv::Point2d c, double r, const Color& face,
              const Color& ink, double turn_deg) {
  p.Circle(c, r * 1.08, Shade(face, 0.55));
  p.Fill(EllipsePoly(c, {r, r}), Surface{face, {}, Shading::kSphere}, 0);
  for (int i = 0; i < 40; ++i) {
    const cv::Point2d d = Rotate({0, -1}, i * 9.0 + turn_deg);
    const double len = i % 5 == 0 ? 0.2 : 0.1;
    p.Line(c + d * r * 0.95, c + d * r * (0.95 - len), 0.025 * r, ink);
    if (i % 10 == 0) {
      const cv::Point2d at = c + d * r * 0.62;
      p.Text(std::to_string(i * 10 / 4),
             {at.x - 0.13 * r, at.y - 0.1 * r, 0.26 * r, 0.2 * r},
             cv::FONT_HERSHEY_SIMPLEX, ink);
    }
  }
  p.Circle(c, r * 0.28, Shade(face, 0.8));
  p.Fill(
      Poly{c + cv::Point2d(-0.06 * r, -1.2 * r),
           c + cv::Point2d(0.06 * r, -1.2 * r), c + cv::Point2d(0, -1.05 * r)},
      ink);
}

void DrawKeyhole(Painter& p, cv::Point2d c, double size, const Color& metal,
                 bool released) {
  p.Circle(c, size / 2, Shade(metal, 0.8));
  p.Circle(c, size * 0.4, metal);
  const double a = released ? 90.0 : 0.0;
  p.Fill(Transformed(RectPoly({c.x - 0.05 * size, c.y - 0.28 * size, 0.1 * size,
                               0.56 * size}),
                     c, a),
         Color(20, 20, 20));
}

}  // namespace iom::sim
