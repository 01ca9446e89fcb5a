#include "robot/sim/render/objects.h"

#include <algorithm>
#include <array>

namespace iom::sim {
namespace {

using DrawFn = void (*)(Painter&, const Appearance&, const RenderState&);

// Indexed by TaskKind.
constexpr std::array<DrawFn, 11> kDrawers = {
    DrawMicrowave, DrawDoor,           DrawBottle,        DrawCabinet,
    DrawPen,       DrawPressureCooker, DrawCoffeeMachine, DrawWindow,
    DrawLamp,      DrawSafe,           DrawGeneric};

}  // namespace

void DrawObject(Painter& p, const Appearance& a, const RenderState& s) {
  const size_t index = static_cast<size_t>(a.kind);
  kDrawers[std::min(index, kDrawers.size() - 1)](p, a, s);
}

cv::Rect2d ObjectExtent(const Appearance& a, const RenderState& s) {
  // A leaf swung towards the viewer can reach most of its own width past the
  // hinge and, magnified by perspective, half the height above and below; a
  // pen parts sideways; lids and caps rise by up to 0.4. Closed,
  // only frames, curtains and handles stand a little proud of the body.
  double mx = 0.25, my = 0.25;
  if (a.kind == TaskKind::kPressureCooker) mx = 0.4 * a.aspect;  // handles
  if (s.open > 0) {
    mx = std::max(0.75 * a.aspect, 0.4) + 0.2;
    my = 0.65;
  }
  if (s.lift > 0) {
    my = std::max(my, 0.45);
    if (a.kind == TaskKind::kPen) mx = std::max(mx, a.split * a.aspect);
  }
  return {-mx, -my, a.aspect + 2 * mx, 1.0 + 2 * my};
}

}  // namespace iom::sim
