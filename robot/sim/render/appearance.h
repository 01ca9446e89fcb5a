// Appearance: what one simulated object instance looks like.
//
// The simulator gives every instance of a task its own Appearance, drawn from
// a seed, and renders it anew for each encounter (render.h). Recognition in
// iomd must tell instances apart from these pictures alone, so an Appearance
// carries the things that identify real objects: body shape and proportions,
// colours, the style and placement of handles, knobs and caps, printed brand
// and model text, a logo and a surface texture. Parameters are spread so that
// two random instances rarely look alike; LookAlike() makes the deliberate
// exception (same model, tiny differences) for perceptual-aliasing tests.
//
// Several fields are interpreted per task (body_variant, part_count, split);
// their meaning is listed next to each task's drawing code (objects_*.cc) and
// summarised here:
//
//   task            body_variant           part_count        split
//   microwave       window shape           control buttons   door width
//   door            panel layout           -                 handle height
//   bottle          body profile           -                 neck width
//   cabinet         drawer/door layout     drawers           top drawer height
//   pen             barrel profile         grip rings        cap length
//   pressure-cooker pot handles            -                 lid height
//   coffee-machine  side tank/top tank/hopper  buttons       head height
//   window          casement/pair/sliding  panes per sash    sash division
//   lamp            shade shape            -                 shade height
//   safe            dial or keypad         keypad keys       door inset
//
// Any other task name gets a generic boxed appliance, so tasks registered at
// run time still render.
//
// Thread-safety: plain value types; the free functions are pure.
#ifndef IOM_ROBOT_SIM_RENDER_APPEARANCE_H_
#define IOM_ROBOT_SIM_RENDER_APPEARANCE_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace iom::sim {

// BGR colour, channels in [0, 255].
using Color = cv::Scalar;

enum class TaskKind : uint8_t {
  kMicrowave,
  kDoor,
  kBottle,
  kCabinet,
  kPen,
  kPressureCooker,
  kCoffeeMachine,
  kWindow,
  kLamp,
  kSafe,
  kGeneric,  // a task outside the shipped catalog
};

// The catalog's task names in catalog order ("microwave", ..., "safe").
std::span<const std::string_view> CatalogTasks();
// kGeneric for names outside the catalog.
TaskKind TaskKindFromName(std::string_view task);

// A surface pattern, drawn over a base colour.
enum class Pattern : uint8_t {
  kPlain,
  kStripes,
  kDots,
  kChecker,
  kWaves,
  kGrid,
  kSpeckle,
  kRings,
  kZigzag,
  kWood,
  kCount,
};

struct Texture {
  Pattern pattern = Pattern::kPlain;
  Color color;             // ink of the pattern
  double scale = 0.08;     // period, in body heights
  double angle_deg = 0.0;  // orientation of stripes, waves, grids
};

enum class HandleStyle : uint8_t {
  kBar,       // a pull bar on two stand-offs
  kLever,     // a lever on a round rose
  kKnob,      // a round knob
  kRecessed,  // a grip cut into the surface
  kRing,      // a hanging ring pull
  kTBar,      // a T-shaped turn handle
  kButton,    // a push button (microwave door release)
  kCount,
};

enum class CapStyle : uint8_t {
  kRibbed,  // vertical grip ridges
  kSmooth,
  kDome,
  kSport,  // a nozzle on top
  kFlip,   // a hinged flip-top
  kCount,
};

enum class LogoShape : uint8_t {
  kNone,
  kCircle,
  kTriangle,
  kStar,
  kDiamond,
  kChevron,
  kRings,
  kCrescent,
  kCross,
  kHexagon,
  kBolt,
  kCount,
};

// Printed text on the object: a large brand and a small model line.
struct Label {
  std::string brand;  // e.g. "KORVEX"
  std::string model;  // e.g. "MX-420"
  int font = 0;       // a cv::HersheyFonts value, maybe | FONT_ITALIC
  Color ink;
  Color background;           // the label's own ground (bottles, plates)
  cv::Point2d pos{0.5, 0.5};  // centre, relative to the area the task gives it
  double size = 1.0;          // relative to the task's nominal label height
};

struct Logo {
  LogoShape shape = LogoShape::kNone;
  Color color;
  cv::Point2d pos{0.5, 0.5};  // centre, relative to the task's logo area
  double size = 1.0;
};

// A small blemish that tells a look-alike from its twin: a sticker, a scuff
// or a scratch. Random instances have none.
struct Mark {
  enum Kind : uint8_t { kSticker, kScuff, kScratch };
  Kind kind = kSticker;
  cv::Point2d pos;     // relative to the body rectangle, [0, 1]^2
  double size = 0.04;  // in body heights
  double angle_deg = 0.0;
  Color color;
};

struct Appearance {
  std::string task;  // the task name it was made for
  TaskKind kind = TaskKind::kGeneric;
  uint64_t detail_seed = 0;  // places dots, speckles and other fine detail

  // The body occupies [0, aspect] x [0, 1] in model units (body heights).
  double aspect = 1.0;   // width / height
  double corner = 0.05;  // corner radius, fraction of the shorter side
  int body_variant = 0;  // see the table above
  int part_count = 0;
  double split = 0.5;

  Color body;    // main shell
  Color panel;   // door, front panel, label band or shade
  Color trim;    // frames, rims, plinths
  Color accent;  // handle, knob or cap
  Color glass;   // windows, displays, translucent parts
  Texture body_texture;
  Texture panel_texture;

  HandleStyle handle = HandleStyle::kBar;
  double handle_size = 1.0;  // relative to the task's nominal handle size
  bool hinge_left = true;    // which side doors hinge on
  CapStyle cap = CapStyle::kRibbed;

  Label label;
  Logo logo;
  std::vector<Mark> marks;
};

// A random instance of `task`, fully determined by (task, instance_seed).
Appearance RandomAppearance(std::string_view task, uint64_t instance_seed);

// A near-identical instance of the same model: colours shifted by a few
// levels, geometry by a fraction of a percent, and one or two small marks
// (sticker, scuff, scratch). Determined by (base, seed).
Appearance LookAlike(const Appearance& base, uint64_t seed);

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_RENDER_APPEARANCE_H_
