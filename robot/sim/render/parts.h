// Parts shared by the per-task object drawings: handles, printed labels,
// logos, boxes, hinged leaves, drawers and wear marks. All coordinates are
// model units (body heights); see painter.h.
//
// Thread-safety: pure functions of their arguments, drawing through the
// caller's Painter.
#ifndef IOM_ROBOT_SIM_RENDER_PARTS_H_
#define IOM_ROBOT_SIM_RENDER_PARTS_H_

#include <functional>
#include <opencv2/core.hpp>
#include <optional>

#include "robot/sim/render/appearance.h"
#include "robot/sim/render/painter.h"

namespace iom::sim {

// A handle of the given style centred at `centre`. `size` is its long
// dimension; `vertical` orients bars; `turn_deg` rotates levers, knobs and
// T-bars (a door handle being turned).
void DrawHandle(Painter& p, HandleStyle style, cv::Point2d centre, double size,
                bool vertical, const Color& color, double turn_deg = 0.0);

// Brand over model line inside `area`, placed by label.pos and label.size.
// Without `printed_on` the label is a plate or sticker with its own ground;
// with it, the text is printed straight onto a surface of that colour, in
// the label's ink unless that would not read on it.
void DrawLabel(Painter& p, const Label& label, const cv::Rect2d& area,
               std::optional<Color> printed_on = std::nullopt);

// The label's ink, or a contrasting one where it would vanish on `surface`.
Color InkOn(const Label& label, const Color& surface);

// The logo inside a square of side `size` centred at `centre`; `ground` is
// the colour it is printed on (cut-outs are drawn in it).
void DrawLogo(Painter& p, const Logo& logo, cv::Point2d centre, double size,
              const Color& ground);

// The look-alike marks over the body rectangle [0, aspect] x [0, 1].
void DrawMarks(Painter& p, const Appearance& a);

// A box seen slightly from above and to the left: a top face and a right
// side face of `depth` model units behind the front.
void DrawBox(Painter& p, const cv::Rect2d& front, double depth,
             const Surface& surface, uint64_t seed, double radius = 0.0);

// The dark inside of an opening (cavity behind a door or drawer).
void DrawCavity(Painter& p, const cv::Rect2d& r, const Color& lining);

// A leaf (door, lid, casement) hinged on one vertical edge, swung towards
// the viewer by `open` (0 closed, 1 about 105 degrees). `front` draws the
// closed leaf in place; `back` colours its inside when it has swung past
// edge-on.
void DrawSwing(Painter& p, const cv::Rect2d& leaf, bool hinge_left, double open,
               const Color& back, const std::function<void(Painter&)>& front);

// A drawer pulled out by `open` (0 closed, 1 fully): the front moves down
// and grows as it nears the viewer, showing its sides and the cavity.
void DrawDrawer(Painter& p, const cv::Rect2d& front_rect, double open,
                const Color& side, const std::function<void(Painter&)>& front);

// A round dial with tick marks and numbers, rotated by turn_deg.
void DrawDial(Painter& p, cv::Point2d centre, double radius, const Color& face,
              const Color& ink, double turn_deg);

// A keyhole; `released` turns its slot a quarter.
void DrawKeyhole(Painter& p, cv::Point2d centre, double size,
                 const Color& metal, bool released);

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_RENDER_PARTS_H_
