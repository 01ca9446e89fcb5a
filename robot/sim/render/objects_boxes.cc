// Box-shaped objects: microwave, cabinet, safe, coffee machine and the
// generic appliance used for tasks outside the catalog.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "robot/sim/render/objects.h"
#include "robot/sim/render/parts.h"
#include "robot/sim/render/rng.h"

namespace iom::sim {
namespace {

const Color kWhite(255, 255, 255);

cv::Rect2d Inset(const cv::Rect2d& r, double d) {
  return {r.x + d, r.y + d, r.width - 2 * d, r.height - 2 * d};
}

// A bevelled front: light upper-left edge, dark lower-right edge.
void Bevel(Painter& p, const cv::Rect2d& r, const Color& base, double w) {
  p.Line(r.tl(), {r.br().x, r.y}, w, Shade(base, 1.3));
  p.Line(r.tl(), {r.x, r.br().y}, w, Shade(base, 1.2));
  p.Line({r.x, r.br().y}, r.br(), w, Shade(base, 0.6));
  p.Line({r.br().x, r.y}, r.br(), w, Shade(base, 0.65));
}

// A segment display showing `text` in a dark window.
void Display(Painter& p, const cv::Rect2d& r, const Color& glass,
             const std::string& text, bool lit, const Color& glow) {
  p.Rect(r, Shade(glass, 0.5), 0.1 * r.height);
  p.Text(text, Inset(r, 0.15 * r.height), cv::FONT_HERSHEY_SIMPLEX,
         lit ? glow : Shade(glow, 0.35));
}

// A microwave's control panel: display, keypad or knobs, release button.
void MicrowavePanel(Painter& p, const Appearance& a, const cv::Rect2d& r,
                    const RenderState& s) {
  p.Fill(RectPoly(r, 0.02), Surface{a.trim, {}, Shading::kTopLight}, 0);
  Rng rng(a.detail_seed);
  const std::string clock =
      std::to_string(rng.Int(1, 12)) + ":" + std::to_string(rng.Int(10, 59));
  Display(p, {r.x + 0.1 * r.width, r.y + 0.05, 0.8 * r.width, 0.12}, a.glass,
          clock, s.light_on || a.part_count % 2 == 0,
          Hsv(rng.Uniform(0, 360), 0.7, 1));
  const bool knobs = a.part_count <= 4;
  const double top = r.y + 0.24;
  if (knobs) {  // two rotary dials; the upper one is the timer
    for (int i = 0; i < 2; ++i) {
      DrawHandle(p, HandleStyle::kKnob,
                 {r.x + r.width / 2, top + 0.1 + i * 0.24}, 0.5 * r.width,
                 false, a.accent, i == 0 ? s.turn * 360.0 : 30.0);
    }
  } else {
    const int cols = a.part_count >= 9 ? 3 : 2;
    const double bw = r.width * 0.8 / cols;
    for (int i = 0; i < a.part_count; ++i) {
      const cv::Rect2d b(r.x + 0.1 * r.width + (i % cols) * bw,
                         top + (i / cols) * 0.085, bw * 0.86, 0.068);
      p.Rect(b, a.accent, 0.015);
      p.Text(std::to_string(i + 1), Inset(b, 0.012), cv::FONT_HERSHEY_SIMPLEX,
             ContrastInk(a.accent));
    }
  }
  if (a.handle == HandleStyle::kButton) {
    const cv::Rect2d b(r.x + 0.12 * r.width, r.br().y - 0.16, 0.76 * r.width,
                       0.1);
    p.Rect(b, Shade(a.accent, 0.5), 0.02);
    const cv::Rect2d face = s.released ? Inset(b, 0.012) : Inset(b, 0.004);
    p.Rect(face, s.released ? Shade(a.accent, 0.7) : a.accent, 0.02);
    p.Text("OPEN", Inset(face, 0.015), cv::FONT_HERSHEY_DUPLEX,
           ContrastInk(a.accent));
  }
}

void MicrowaveDoor(Painter& p, const Appearance& a, const cv::Rect2d& door) {
  p.Fill(RectPoly(door, 0.02),
         Surface{a.panel, a.panel_texture, Shading::kFlat}, a.detail_seed);
  const cv::Rect2d win(door.x + 0.08, door.y + 0.08, door.width - 0.3,
                       door.height - 0.26);
  const Surface glass{a.glass,
                      {Pattern::kDots, Shade(a.glass, 1.8), 0.022, 0.0},
                      Shading::kFlat};
  if (a.body_variant == 2) {
    p.Fill(EllipsePoly((win.tl() + win.br()) * 0.5,
                       {win.width / 2, win.height / 2}),
           glass, 1);
  } else {
    const double radius = a.body_variant == 1 ? 0.08 : 0.01;
    p.Fill(RectPoly(a.body_variant == 3 ? Inset(door, 0.03) : win, radius),
           glass, 1);
  }
  // A reflection streak across the glass.
  p.Fill(Poly{{win.x + 0.1, win.br().y},
              {win.x + 0.18, win.br().y},
              {win.x + 0.38, win.y},
              {win.x + 0.3, win.y}},
         Mix(a.glass, kWhite, 0.25));
  DrawLabel(p, a.label,
            {door.x + 0.06, door.br().y - 0.17, door.width - 0.3, 0.15},
            a.panel);
  DrawLogo(p, a.logo, {door.x + 0.12, door.y + 0.04}, 0.06, a.panel);
  const cv::Point2d grip(door.br().x - 0.1, door.y + door.height / 2);
  if (a.handle == HandleStyle::kBar || a.handle == HandleStyle::kRecessed) {
    DrawHandle(p, a.handle, grip, 0.55 * a.handle_size, true, a.accent);
  }
}

}  // namespace

void DrawMicrowave(Painter& p, const Appearance& a, const RenderState& s) {
  const double w = a.aspect;
  DrawBox(p, {0, 0, w, 1}, 0.12,
          Surface{a.body, a.body_texture, Shading::kTopLight}, a.detail_seed,
          a.corner);
  for (double x : {0.1, w - 0.1})
    p.Rect({x - 0.06, 0.99, 0.12, 0.04}, Color(30, 30, 30));
  const double door_w = w * a.split;
  const cv::Rect2d door(0.04, 0.05, door_w - 0.04, 0.9);
  MicrowavePanel(p, a, {door_w + 0.03, 0.05, w - door_w - 0.07, 0.9}, s);
  if (s.open > 0) {
    const Color lining = Mix(a.body, kWhite, 0.6);
    DrawCavity(p, door, s.light_on ? lining : Shade(lining, 0.8));
    p.Fill(EllipsePoly({door.x + door.width / 2, door.br().y - 0.14},
                       {door.width * 0.3, 0.05}),
           Mix(a.glass, kWhite, 0.5));
  }
  DrawSwing(p, door, true, s.open, Shade(a.panel, 0.7), [&](Painter& q) {
    MicrowaveDoor(q, a, door);
    DrawMarks(q, a);
  });
}

namespace {

void CabinetDrawer(Painter& p, const Appearance& a, const cv::Rect2d& r,
                   int index, const RenderState& s, bool lock) {
  p.Fill(RectPoly(r, 0.01), Surface{a.panel, a.panel_texture, Shading::kFlat},
         a.detail_seed + static_cast<uint64_t>(index));
  Bevel(p, r, a.panel, 0.01);
  const cv::Point2d c(r.x + r.width / 2, r.y + std::min(0.35 * r.height, 0.08));
  const bool vertical = r.height > r.width;
  DrawHandle(p, a.handle, c + cv::Point2d(0, 0.02), 0.3 * a.handle_size,
             vertical, a.accent);
  if (a.body_variant == 0 && a.part_count >= 3) {  // filing-style card holder
    const cv::Rect2d card(c.x - 0.1, c.y + 0.08, 0.2, 0.07);
    p.Rect(card, Color(235, 240, 240));
    p.Outline(RectPoly(card), 0.006, a.accent);
    p.Text(a.label.model.substr(0, 2) + std::to_string(index + 1),
           Inset(card, 0.01), cv::FONT_HERSHEY_SIMPLEX, Color(40, 40, 40));
  }
  if (lock)
    DrawKeyhole(p, {r.br().x - 0.07, r.y + 0.06}, 0.05, Color(150, 170, 180),
                s.released);
}

}  // namespace

void DrawCabinet(Painter& p, const Appearance& a, const RenderState& s) {
  const double w = a.aspect;
  DrawBox(p, {0, 0.02, w, 0.92}, 0.15,
          Surface{a.body, a.body_texture, Shading::kFlat}, a.detail_seed, 0.0);
  p.Rect({-0.03, -0.01, w + 0.06, 0.05}, a.trim, 0.01);      // top slab
  p.Rect({0.02, 0.94, w - 0.04, 0.06}, Shade(a.trim, 0.6));  // plinth
  const cv::Rect2d area(0.04, 0.07, w - 0.08, 0.84);
  const int columns = a.body_variant == 2 ? 2 : 1;
  const double col_w = area.width / columns;
  const double top_h = area.height * a.split;
  const int rows = a.body_variant == 1 ? 1 : a.part_count - 1;
  const double gap = 0.015;
  // Lower fronts first; the top-left drawer is the one that opens.
  for (int c = 0; c < columns; ++c) {
    const double x = area.x + c * col_w;
    if (a.body_variant == 1) {
      for (int d = 0; d < 2; ++d) {
        const cv::Rect2d door(x + d * col_w / 2 + gap / 2, area.y + top_h + gap,
                              col_w / 2 - gap, area.height - top_h - gap);
        CabinetDrawer(p, a, door, 10 + d, s, false);
      }
      continue;
    }
    const double h = (area.height - top_h) / std::max(1, rows);
    for (int r = 0; r < rows; ++r) {
      CabinetDrawer(
          p, a,
          {x + gap / 2, area.y + top_h + r * h + gap, col_w - gap, h - gap},
          1 + r + c * rows, s, false);
    }
    if (c == 1)
      CabinetDrawer(p, a, {x + gap / 2, area.y, col_w - gap, top_h}, 99, s,
                    false);
  }
  const cv::Rect2d top(area.x + gap / 2, area.y, col_w - gap, top_h);
  DrawDrawer(p, top, s.open, Shade(a.body, 0.8), [&](Painter& q) {
    CabinetDrawer(q, a, top, 0, s, true);
    DrawLabel(q, a.label,
              {top.x + 0.02, top.y + 0.1 * top.height, top.width * 0.35,
               top.height * 0.5});
  });
  DrawLogo(p, a.logo, {w - 0.08, 0.97}, 0.05, Shade(a.trim, 0.6));
  DrawMarks(p, a);
}

namespace {

void SafeDoorFront(Painter& p, const Appearance& a, const cv::Rect2d& door,
                   const RenderState& s) {
  p.Fill(RectPoly(door, 0.02),
         Surface{a.panel, a.panel_texture, Shading::kTopLight}, a.detail_seed);
  Bevel(p, door, a.panel, 0.02);
  Bevel(p, Inset(door, 0.05), a.panel, 0.012);
  const cv::Point2d c(door.x + door.width * 0.5, door.y + door.height * 0.42);
  const double r = 0.15 * std::min(door.width, door.height) / 0.6;
  if (a.body_variant == 0) {
    DrawDial(p, c, r, a.accent, ContrastInk(a.accent), s.turn * 360.0);
  } else {  // electronic keypad with a small display
    const cv::Rect2d pad(c.x - 0.13, c.y - 0.2, 0.26, 0.38);
    p.Rect(pad, Shade(a.trim, 0.5), 0.02);
    Display(p, {pad.x + 0.03, pad.y + 0.03, pad.width - 0.06, 0.07}, a.glass,
            s.released ? "OPEN" : "----", true, Color(80, 255, 120));
    for (int i = 0; i < a.part_count; ++i) {
      const cv::Rect2d key(pad.x + 0.03 + (i % 3) * 0.068,
                           pad.y + 0.12 + (i / 3) * 0.062, 0.056, 0.05);
      p.Rect(key, a.accent, 0.01);
      p.Text(std::to_string((i + 1) % 10), Inset(key, 0.008),
             cv::FONT_HERSHEY_SIMPLEX, ContrastInk(a.accent));
    }
  }
  const cv::Point2d h(c.x + (a.hinge_left ? 0.12 : -0.12),
                      door.y + door.height * 0.76);
  if (a.handle == HandleStyle::kRing) {  // a spoked wheel
    for (int i = 0; i < 3; ++i) {
      const double ang = (i * 60.0 + (s.released ? 40.0 : 0.0)) * CV_PI / 180.0;
      const cv::Point2d d(std::cos(ang) * 0.13, std::sin(ang) * 0.13);
      p.Line(h - d, h + d, 0.025, a.accent);
    }
    p.Circle(h, 0.04, Shade(a.accent, 0.8));
  } else {
    DrawHandle(p, a.handle, h, 0.3 * a.handle_size, false, a.accent,
               s.released ? 45.0 : 0.0);
  }
  DrawLabel(p, a.label,
            {door.x + 0.08, door.y + 0.05, door.width - 0.16, 0.11});
  DrawLogo(p, a.logo, {door.br().x - 0.1, door.br().y - 0.1}, 0.08, a.panel);
  DrawMarks(p, a);
}

}  // namespace

void DrawSafe(Painter& p, const Appearance& a, const RenderState& s) {
  const double w = a.aspect;
  DrawBox(p, {0, 0, w, 1}, 0.18,
          Surface{a.body, a.body_texture, Shading::kTopLight}, a.detail_seed,
          a.corner);
  const double inset = a.split;
  const cv::Rect2d door(inset, inset, w - 2 * inset, 1 - 2 * inset);
  const double hinge_x = a.hinge_left ? door.x - 0.01 : door.br().x + 0.01;
  for (double y : {0.2, 0.75}) {
    p.Fill(
        RectPoly({hinge_x - 0.02, door.y + y * door.height - 0.06, 0.04, 0.12},
                 0.02),
        Surface{a.trim, {}, Shading::kCylinder}, 0);
  }
  if (s.open > 0) {
    DrawCavity(p, door, a.trim);
    p.Rect(
        {door.x + 0.04, door.y + door.height * 0.55, door.width - 0.08, 0.025},
        Shade(a.trim, 1.3));
  }
  DrawSwing(p, door, a.hinge_left, s.open, Shade(a.panel, 0.75),
            [&](Painter& q) { SafeDoorFront(q, a, door, s); });
}

namespace {

// The lid on top (a clear water tank or an opaque bean hopper), hinged at
// the back: opening tilts its front edge up and towards the viewer.
void CoffeeLid(Painter& p, const Appearance& a, double open) {
  const double w = a.aspect, lid_y = -0.06 - 0.3 * open;
  if (open > 0) {
    p.Fill(EllipsePoly({w * 0.55, 0.0}, {w * 0.3, 0.04}), Color(25, 20, 20));
  }
  const Color lid =
      a.body_variant == 1 ? Mix(a.glass, kWhite, 0.45) : Shade(a.trim, 1.1);
  p.Fill(Poly{{w * 0.2, 0.0},
              {w * 0.9, 0.0},
              {w * 0.92 + 0.05 * open, lid_y},
              {w * 0.18 - 0.05 * open, lid_y}},
         Surface{lid, {}, Shading::kTopLight}, 0);
}

// A clear side tank with water and a level scale.
void CoffeeTank(Painter& p, const Appearance& a, double tank_w) {
  p.Rect({0, 0.08, tank_w, 0.8}, Mix(a.glass, kWhite, 0.45), 0.03);
  p.Rect({0.01, 0.35, tank_w - 0.02, 0.52},
         Mix(a.glass, Color(200, 120, 60), 0.3), 0.02);
  for (int i = 1; i < 5; ++i) {
    p.Line({0.01, 0.08 + i * 0.15}, {0.05, 0.08 + i * 0.15}, 0.006, kWhite);
  }
}

// Controls on the head: display, buttons, the rotary knob, power light and
// the brand.
void CoffeeControls(Painter& p, const Appearance& a, const cv::Rect2d& front,
                    const RenderState& s) {
  Display(p, {front.x + 0.05, 0.06, front.width * 0.4, 0.08}, a.glass,
          a.label.model, s.light_on, Color(255, 200, 80));
  for (int i = 0; i < a.part_count; ++i) {
    p.Circle({front.x + 0.08 + i * 0.075, 0.2}, 0.028, a.accent);
    p.Circle({front.x + 0.08 + i * 0.075, 0.2}, 0.012, ContrastInk(a.accent));
  }
  DrawHandle(p, HandleStyle::kKnob, {front.br().x - 0.1, 0.12},
             0.4 * a.handle_size, false, a.accent, s.turn * 360.0);
  p.Circle({front.br().x - 0.1, 0.24}, 0.015,
           s.light_on ? Color(90, 255, 90) : Color(30, 60, 30));
  DrawLabel(p, a.label,
            {front.x + front.width * 0.45, 0.05, front.width * 0.35, 0.1},
            a.body);
}

}  // namespace

void DrawCoffeeMachine(Painter& p, const Appearance& a, const RenderState& s) {
  const double w = a.aspect;
  const double tank_w = a.body_variant == 0 ? 0.22 * w : 0.0;
  CoffeeLid(p, a, s.open);
  DrawBox(p, {tank_w, 0, w - tank_w, 1}, 0.14,
          Surface{a.body, a.body_texture, Shading::kTopLight}, a.detail_seed,
          a.corner);
  if (tank_w > 0) CoffeeTank(p, a, tank_w);
  const cv::Rect2d front(tank_w + 0.04, 0.04, w - tank_w - 0.08, 0.92);
  // The brew recess under the head, with its spout, and the drip tray.
  const cv::Rect2d recess(front.x + 0.1 * front.width, a.split,
                          0.8 * front.width, 0.78 - a.split);
  p.Rect(recess, Shade(a.trim, 0.35), 0.03);
  p.Fill(RectPoly({recess.x + recess.width * 0.38, recess.y,
                   recess.width * 0.24, 0.07},
                  0.02),
         Surface{Color(190, 190, 195), {}, Shading::kCylinder}, 0);
  p.Fill(RectPoly({front.x + 0.04, 0.8, front.width - 0.08, 0.1}, 0.02),
         Surface{a.trim,
                 {Pattern::kGrid, Shade(a.trim, 0.5), 0.03, 0},
                 Shading::kFlat},
         2);
  CoffeeControls(p, a, front, s);
  DrawLogo(p, a.logo, {recess.x + recess.width / 2, recess.br().y - 0.1}, 0.12,
           Shade(a.trim, 0.35));
  DrawMarks(p, a);
}

void DrawGeneric(Painter& p, const Appearance& a, const RenderState& s) {
  const double w = a.aspect;
  DrawBox(p, {0, 0, w, 1}, 0.12,
          Surface{a.body, a.body_texture, Shading::kTopLight}, a.detail_seed,
          a.corner);
  const cv::Rect2d panel(0.08, 0.08, w - 0.16, 0.84);
  if (s.open > 0) DrawCavity(p, panel, a.trim);
  DrawSwing(
      p, panel, a.hinge_left, s.open, Shade(a.panel, 0.7), [&](Painter& q) {
        q.Fill(RectPoly(panel, 0.03),
               Surface{a.panel, a.panel_texture, Shading::kFlat},
               a.detail_seed);
        DrawLabel(q, a.label, {panel.x, panel.y + 0.05, panel.width, 0.2});
        DrawLogo(q, a.logo, {panel.x + panel.width / 2, panel.y + 0.5}, 0.2,
                 a.panel);
        const double hx = a.hinge_left ? panel.br().x - 0.08 : panel.x + 0.08;
        DrawHandle(q, a.handle, {hx, panel.y + panel.height / 2},
                   0.3 * a.handle_size, true, a.accent, s.turn * 360.0);
        DrawMarks(q, a);
      });
}

}  // namespace iom::sim
