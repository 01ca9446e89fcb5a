// Per-task object drawings, in model units: the body spans
// [0, aspect] x [0, 1]; moving parts (open doors, lifted caps) may reach
// outside it, within ObjectExtent().
//
// Thread-safety: pure functions drawing through the caller's Painter.
#ifndef IOM_ROBOT_SIM_RENDER_OBJECTS_H_
#define IOM_ROBOT_SIM_RENDER_OBJECTS_H_

#include <opencv2/core.hpp>

#include "robot/sim/render/appearance.h"
#include "robot/sim/render/painter.h"
#include "robot/sim/render/render.h"

namespace iom::sim {

// Draws the instance in the given state (dispatching on appearance.kind).
void DrawObject(Painter& p, const Appearance& a, const RenderState& s);

// A model-space rectangle that holds the drawing in state `s`.
cv::Rect2d ObjectExtent(const Appearance& a, const RenderState& s);

// The individual tasks (objects_boxes.cc, objects_round.cc,
// objects_openings.cc).
void DrawMicrowave(Painter& p, const Appearance& a, const RenderState& s);
void DrawCabinet(Painter& p, const Appearance& a, const RenderState& s);
void DrawSafe(Painter& p, const Appearance& a, const RenderState& s);
void DrawCoffeeMachine(Painter& p, const Appearance& a, const RenderState& s);
void DrawGeneric(Painter& p, const Appearance& a, const RenderState& s);
void DrawBottle(Painter& p, const Appearance& a, const RenderState& s);
void DrawPen(Painter& p, const Appearance& a, const RenderState& s);
void DrawPressureCooker(Painter& p, const Appearance& a, const RenderState& s);
void DrawLamp(Painter& p, const Appearance& a, const RenderState& s);
void DrawDoor(Painter& p, const Appearance& a, const RenderState& s);
void DrawWindow(Painter& p, const Appearance& a, const RenderState& s);

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_RENDER_OBJECTS_H_
