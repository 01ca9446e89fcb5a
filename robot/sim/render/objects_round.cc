// Round objects: bottle, pen, pressure cooker and lamp. Their rotating caps
// and lids show a turn through parts that travel around the axis (grip
// ridges, a clip, a handle, a marker), visible only on the near side.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "robot/sim/render/objects.h"
#include "robot/sim/render/parts.h"
#include "robot/sim/render/rng.h"

namespace iom::sim {
namespace {

constexpr double kPi = std::numbers::pi;
const Color kWhite(255, 255, 255);

// Half-width of a bottle at height y (model units).
double BottleHalfWidth(const Appearance& a, double y, double neck_end) {
  const double half = a.aspect / 2, neck = half * a.split;
  const double shoulder = 0.1 + a.corner;
  if (y <= neck_end) return neck;
  const double t = std::min(1.0, (y - neck_end) / shoulder);
  const double rise = a.body_variant == 1
                          ? std::pow(t, 0.3)
                          : std::sqrt(1.0 - (1.0 - t) * (1.0 - t));
  const double u = (y - neck_end) / (1.0 - neck_end);  // 0 at neck, 1 at base
  double full = half;
  if (a.body_variant == 2) full = half * (0.8 + 0.2 * u);
  if (a.body_variant == 3)
    full = half * std::sqrt(std::max(0.05, 1.0 - std::pow(2 * u - 1.1, 4)));
  if (a.body_variant == 4) full = half * (1.0 - 0.16 * std::sin(kPi * u));
  const double bottom = std::min(1.0, (1.0 - y) / 0.03);  // rounded base edge
  return (neck + (full - neck) * rise) * (0.92 + 0.08 * std::sqrt(bottom));
}

// A rotating cap: ridges and a marker travel with `turn`.
void DrawCap(Painter& p, const Appearance& a, const cv::Rect2d& r,
             double turn) {
  const double cx = r.x + r.width / 2, radius = r.width / 2;
  const Surface surface{a.accent, {}, Shading::kCylinder};
  if (a.cap == CapStyle::kDome) {
    p.Fill(EllipsePoly({cx, r.y + 0.2 * r.height}, {radius, 0.3 * r.height}),
           surface, 0);
  }
  if (a.cap == CapStyle::kSport) {
    p.Fill(RectPoly({cx - radius * 0.35, r.y - 0.45 * r.height, radius * 0.7,
                     0.6 * r.height},
                    0.02),
           Surface{Shade(a.accent, 0.8), {}, Shading::kCylinder}, 0);
  }
  p.Fill(RectPoly(r, 0.015), surface, 0);
  const double phase = 2 * kPi * turn;
  if (a.cap == CapStyle::kRibbed) {
    constexpr int kRidges = 16;
    for (int k = 0; k < kRidges; ++k) {
      const double phi = 2 * kPi * k / kRidges + phase;
      if (std::cos(phi) < 0.15) continue;
      const double x = cx + radius * 0.95 * std::sin(phi);
      p.Line({x, r.y + 0.1 * r.height}, {x, r.br().y - 0.1 * r.height},
             0.012 * std::cos(phi) + 0.003, Shade(a.accent, 0.55));
    }
  }
  if (a.cap == CapStyle::kFlip) {
    p.Line({r.x, r.y + 0.35 * r.height}, {r.br().x, r.y + 0.35 * r.height},
           0.006, Shade(a.accent, 0.5));
  }
  const double mphi = phase + 0.6;  // the printed marker on the cap skirt
  if (std::cos(mphi) > 0.1) {
    p.Circle({cx + radius * 0.8 * std::sin(mphi), r.y + 0.62 * r.height},
             0.12 * r.height * std::cos(mphi), a.logo.color);
  }
}

}  // namespace

void DrawBottle(Painter& p, const Appearance& a, const RenderState& s) {
  const double cx = a.aspect / 2, cap_h = 0.12, neck_end = 0.22;
  Poly outline;
  for (int i = 0; i <= 48; ++i) {
    const double y = cap_h + (1.0 - cap_h) * i / 48.0;
    outline.emplace_back(cx - BottleHalfWidth(a, y, neck_end), y);
  }
  for (int i = 48; i >= 0; --i) {
    const double y = cap_h + (1.0 - cap_h) * i / 48.0;
    outline.emplace_back(cx + BottleHalfWidth(a, y, neck_end), y);
  }
  p.Fill(outline, Surface{a.body, a.body_texture, Shading::kCylinder},
         a.detail_seed);
  const double neck = a.aspect / 2 * a.split;
  for (int i = 0; i < 3 && s.lift > 0.05;
       ++i) {  // threads show once the cap is off
    const double y = cap_h + 0.012 + i * 0.022;
    p.Line({cx - neck, y + 0.012}, {cx + neck, y}, 0.006, Shade(a.body, 0.6));
  }
  // The label band, as wide as the narrowest point it wraps.
  const double top = neck_end + 0.1 + a.corner + 0.05, bottom = 0.9;
  double half = a.aspect;
  for (double y = top; y <= bottom; y += 0.05)
    half = std::min(half, BottleHalfWidth(a, y, neck_end));
  const cv::Rect2d band(cx - half, top, 2 * half, bottom - top);
  p.Fill(RectPoly(band),
         Surface{a.label.background, a.panel_texture, Shading::kCylinder},
         a.detail_seed + 1);
  p.Rect({band.x, band.y + band.height * 0.3, band.width, band.height * 0.4},
         Mix(a.label.background, kWhite, 0.15));
  DrawLabel(p, a.label,
            {band.x + 0.03, band.y + band.height * 0.3, band.width - 0.06,
             band.height * 0.4},
            Mix(a.label.background, kWhite, 0.15));
  DrawLogo(p, a.logo, {cx, band.y + band.height * 0.15}, 0.6 * band.width * 0.3,
           a.label.background);
  // Unscrewed but seated, the cap rides a hairline higher (the narrow gap).
  const double raise = s.lift * 0.18 + (std::fabs(s.turn) > 0.01 ? 0.012 : 0.0);
  DrawCap(p, a, {cx - neck * 1.2, -raise, 2.4 * neck, cap_h}, s.turn);
  DrawMarks(p, a);
}

namespace {

// A pen's cap with its left end at x0 - 0.1; the clip travels round it as
// it turns and hides on the far side.
void PenCap(Painter& p, const Appearance& a, double x0, double cap_len,
            double turn) {
  p.Fill(RectPoly({x0 - 0.1, 0.0, cap_len + 0.1, 1.0}, 0.45),
         Surface{a.accent, a.panel_texture, Shading::kTube}, a.detail_seed + 3);
  p.Rect({x0 + cap_len - 0.18, 0.0, 0.18, 1.0}, Shade(a.trim, 1.1), 0.03);
  DrawLogo(p, a.logo, {x0 + cap_len * 0.35, 0.5}, 0.55, a.accent);
  const double phi = 2 * kPi * turn;
  if (std::sin(phi) > -0.15 || std::cos(phi) > 0.5) {
    const double y = 0.5 - 0.58 * std::cos(phi);
    const double w = 0.08 + 0.14 * std::fabs(std::sin(phi));
    p.Fill(RectPoly({x0 + cap_len * 0.15, y - w / 2, cap_len * 0.72, w}, w / 2),
           Surface{a.trim, {}, Shading::kTopLight}, 0);
  }
}

}  // namespace

void DrawPen(Painter& p, const Appearance& a, const RenderState& s) {
  const double len = a.aspect, cap_len = a.split * len;
  const double end = a.body_variant == 2 ? len - 0.35 : len;
  // Pulling the cap off parts the two halves about the pen's centre, so a
  // pen that fills the frame keeps both halves in view.
  const double travel = s.lift * (cap_len + 0.15);
  const double bx = travel / 2, cx = -travel / 2;
  if (a.body_variant == 2) {  // the click button
    p.Fill(RectPoly({bx + end - 0.1, 0.28, 0.45, 0.44}, 0.1),
           Surface{a.accent, {}, Shading::kTube}, 0);
  }
  p.Fill(RectPoly({bx + 0.5, 0.04, end - 0.5, 0.92}, 0.4),
         Surface{a.body, a.body_texture, Shading::kTube}, a.detail_seed);
  if (a.body_variant == 1) {  // hexagonal barrel facets
    for (double y : {0.33, 0.67}) {
      p.Line({bx + cap_len, y}, {bx + end - 0.3, y}, 0.012, Shade(a.body, 0.7));
    }
  }
  // Grip rings and writing tip, hidden under the cap until it comes off.
  const double ring_step = (cap_len - 0.7) / std::max(1, a.part_count);
  for (int i = 0; i < a.part_count; ++i) {
    p.Rect({bx + 0.55 + (i + 0.5) * ring_step - 0.04, 0.1, 0.08, 0.8},
           Shade(a.trim, 0.5), 0.03);
  }
  p.Fill(Poly{{bx + 0.55, 0.2},
              {bx + 0.55, 0.8},
              {bx + 0.12, 0.56},
              {bx + 0.12, 0.44}},
         Surface{Color(185, 185, 190), {}, Shading::kTube}, 0);
  p.Line({bx + 0.12, 0.5}, {bx, 0.5}, 0.05, Color(40, 40, 40));
  const cv::Rect2d print(bx + cap_len + 0.4, 0.2, (end - cap_len) * 0.6, 0.6);
  const Color ink = InkOn(a.label, a.body);
  p.Text(a.label.brand, {print.x, print.y, print.width * 0.6, print.height},
         a.label.font, ink);
  p.Text(a.label.model,
         {print.x + print.width * 0.65, 0.3, print.width * 0.35, 0.4},
         cv::FONT_HERSHEY_SIMPLEX, ink);
  PenCap(p, a, cx, cap_len, s.turn);
  DrawMarks(p, a);
}

namespace {

// The upper half of an ellipse: domes and lamp shades.
Poly UpperHalf(cv::Point2d centre, cv::Size2d half_axes) {
  Poly out = EllipsePoly(centre, half_axes, 0, 48);
  out.erase(out.begin() + 1, out.begin() + 24);
  return out;
}

// A cooker's pot: its handles, the body, the fixed lid-alignment mark and
// the printed label.
void CookerPot(Painter& p, const Appearance& a, const cv::Rect2d& pot) {
  const double w = a.aspect;
  const Surface handle{a.accent, {}, Shading::kTopLight};
  if (a.body_variant == 0) {  // one long handle
    p.Fill(RectPoly({pot.br().x - 0.02, pot.y + 0.02, 0.34 * w, 0.09}, 0.04),
           handle, 0);
  } else {  // two loop handles
    for (double x : {pot.x - 0.12, pot.br().x}) {
      p.Fill(RectPoly({x, pot.y + 0.04, 0.12, 0.08}, 0.03), handle, 0);
    }
  }
  p.Fill(RectPoly(pot, 0.1),
         Surface{a.body, a.body_texture, Shading::kCylinder}, a.detail_seed);
  p.Rect({pot.x, pot.y, pot.width, 0.03}, Shade(a.body, 0.75));
  p.Circle({w / 2, pot.y + 0.015}, 0.012, a.logo.color);
  DrawLabel(p, a.label,
            {pot.x + 0.08, pot.y + 0.12, pot.width - 0.16, pot.height * 0.45});
}

// The lid seated with its rim at `rim`: dome, rim, alignment marks, the
// handle and the pressure valve. The lid turns about its axis, so marks and
// handle travel round it, shifting sideways and (seen from slightly above)
// up as they recede.
void CookerLid(Painter& p, const Appearance& a, const cv::Rect2d& pot,
               double rim, const RenderState& s) {
  const double w = a.aspect, cx = w / 2, dome = a.split * 0.8;
  p.Fill(UpperHalf({cx, rim}, {pot.width * 0.5, dome}),
         Surface{a.panel, {}, Shading::kCylinder}, 0);
  p.Fill(RectPoly({pot.x - 0.03 * w, rim - 0.04, pot.width + 0.06 * w, 0.05},
                  0.02),
         Surface{Shade(a.panel, 0.85), {}, Shading::kCylinder}, 0);
  const double phi = 2 * kPi * s.turn;
  for (int k = 0; k < 4; ++k) {
    const double m = phi + k * kPi / 2 + 0.4;
    if (std::cos(m) < 0.15) continue;
    const double x = cx + pot.width * 0.5 * std::sin(m);
    p.Fill(
        Poly{{x - 0.02, rim - 0.04}, {x + 0.02, rim - 0.04}, {x, rim - 0.005}},
        k == 0 ? a.logo.color : Shade(a.panel, 0.6));
  }
  DrawLogo(p, a.logo, {cx - 0.2 * w, rim - 0.45 * dome}, 0.1, a.panel);
  const cv::Point2d hub(cx, rim - dome), grip_at = hub + cv::Point2d(0, -0.03);
  const double reach = a.body_variant == 0 ? 0.62 * w : 0.28 * w;
  const cv::Point2d end(cx + reach * std::cos(phi),
                        rim - 0.09 - 0.3 * reach * std::sin(phi) -
                            (a.body_variant == 0 ? 0 : dome));
  const Color grip = Shade(a.accent, 0.8);
  const double thick = 0.085 * a.handle_size;
  p.Rect({hub.x - 0.07, hub.y - 0.05, 0.14, 0.07}, Shade(a.trim, 0.8), 0.02);
  p.Line(grip_at, end, thick, grip);
  if (a.body_variant != 0) {  // a bar across the lid
    p.Line(grip_at, hub * 2 - end + cv::Point2d(0, -0.06), thick, grip);
  }
  p.Circle(end, 0.045 * a.handle_size, Shade(grip, 1.3));
  const double valve = s.released ? 0.05 : 0.0;  // raised when released
  p.Fill(
      RectPoly({cx + 0.1 * w, hub.y + 0.02 - valve, 0.06, 0.07 + valve}, 0.01),
      Surface{a.trim, {}, Shading::kCylinder}, 0);
}

// A lamp's stand: base (one of three styles), stem and switch knob.
void LampStand(Painter& p, const Appearance& a, const RenderState& s) {
  const double w = a.aspect, cx = w / 2, shade_h = a.split;
  Rng rng(a.detail_seed);
  const int base_style = rng.Int(0, 2);
  p.Fill(RectPoly({cx - 0.025, shade_h * 0.6, 0.05, 0.88 - shade_h * 0.6}),
         Surface{a.trim, {}, Shading::kCylinder}, 0);
  if (rng.Chance(0.5)) {  // an ornament on the stem
    p.Fill(EllipsePoly({cx, (shade_h + 0.88) / 2}, {0.07, 0.09}),
           Surface{a.trim, {}, Shading::kSphere}, 0);
  }
  const Surface base{a.body, a.body_texture, Shading::kCylinder};
  if (base_style == 0) {  // a round plinth
    p.Fill(EllipsePoly({cx, 0.95}, {0.42 * w, 0.05}), Shade(a.body, 0.6));
    p.Fill(RectPoly({cx - 0.42 * w, 0.86, 0.84 * w, 0.09}, 0.03), base,
           a.detail_seed);
  } else if (base_style == 1) {  // a block
    p.Fill(RectPoly({cx - 0.3 * w, 0.84, 0.6 * w, 0.16}, 0.01), base,
           a.detail_seed);
  } else {  // an urn on a foot
    p.Fill(EllipsePoly({cx, 0.8}, {0.24 * w, 0.18}), base, a.detail_seed);
    p.Rect({cx - 0.2 * w, 0.94, 0.4 * w, 0.06}, Shade(a.body, 0.7), 0.01);
  }
  const HandleStyle knob = a.handle == HandleStyle::kButton
                               ? HandleStyle::kButton
                               : HandleStyle::kKnob;
  DrawHandle(p, knob, {cx + 0.14 * w, 0.92}, 0.18, false, a.accent,
             s.turn * 360.0);
}

}  // namespace

void DrawPressureCooker(Painter& p, const Appearance& a, const RenderState& s) {
  const double pot_top = a.split + 0.12;
  const cv::Rect2d pot(0.1 * a.aspect, pot_top, 0.8 * a.aspect, 0.97 - pot_top);
  CookerPot(p, a, pot);
  const double lift = s.lift * 0.32;
  if (lift > 0.01) {  // the open pot
    p.Fill(EllipsePoly({a.aspect / 2, pot_top}, {pot.width / 2, 0.04}),
           Color(30, 30, 32));
  }
  CookerLid(p, a, pot, pot_top - lift, s);
  DrawMarks(p, a);
}

void DrawLamp(Painter& p, const Appearance& a, const RenderState& s) {
  const double w = a.aspect, cx = w / 2, shade_h = a.split;
  LampStand(p, a, s);
  if (s.light_on) {  // the bulb, glowing below the shade
    p.Fill(EllipsePoly({cx, shade_h + 0.02}, {0.09, 0.07}),
           Color(200, 250, 255));
  }
  const double top_w =
      a.body_variant == 1 ? 0.5 * w : (a.body_variant == 3 ? w : 0.86 * w);
  const Poly shade = a.body_variant == 2
                         ? UpperHalf({cx, shade_h}, {w / 2, shade_h})
                         : Poly{{cx - top_w / 2, 0},
                                {cx + top_w / 2, 0},
                                {w, shade_h},
                                {0, shade_h}};
  const Color cloth =
      s.light_on ? Mix(a.panel, Color(190, 245, 255), 0.55) : a.panel;
  p.Fill(shade, Surface{cloth, a.panel_texture, Shading::kCylinder},
         a.detail_seed + 1);
  if (a.body_variant == 3) {  // panelled square shade
    for (double f : {0.25, 0.5, 0.75}) {
      p.Line({w * f, 0}, {w * f, shade_h}, 0.008, Shade(cloth, 0.7));
    }
  }
  p.Rect({0, shade_h - 0.025, w, 0.025}, Shade(a.trim, 0.9));
  DrawLogo(p, a.logo, {cx + 0.15 * w * (a.logo.pos.x - 0.5), shade_h * 0.55},
           0.12, cloth);
  DrawLabel(p, a.label, {cx - 0.2 * w, 0.87, 0.25 * w, 0.06});
  DrawMarks(p, a);
}

}  // namespace iom::sim
