#include "robot/sim/render/appearance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "robot/sim/render/painter.h"
#include "robot/sim/render/rng.h"

namespace iom::sim {
namespace {

struct Range {
  double lo, hi;
};

constexpr uint32_t Bit(HandleStyle h) { return 1u << static_cast<int>(h); }

// The per-task spread of the random parameters. Ranges follow what real
// objects of the kind look like; within them every parameter is uniform so
// that instances differ along many independent axes.
struct TaskSpec {
  TaskKind kind;
  std::string_view name;
  Range aspect;
  Range corner;
  int variants;  // body_variant in [0, variants)
  int parts_lo, parts_hi;
  Range split;
  uint32_t handles;  // allowed HandleStyle bits
  double neutral;    // chance of a white/black/steel/wood body
};

using H = HandleStyle;

// clang-format off
constexpr std::array<TaskSpec, 11> kSpecs = {{
  // kind                    name               aspect        corner        var parts  split         handles                                                   neutral
  {TaskKind::kMicrowave,     "microwave",       {1.45, 1.9},  {0.02, 0.08}, 4,  2, 12, {0.66, 0.76}, Bit(H::kBar) | Bit(H::kRecessed) | Bit(H::kButton),               0.5},
  {TaskKind::kDoor,          "door",            {0.42, 0.55}, {0.0, 0.01},  6,  0, 0,  {0.48, 0.56}, Bit(H::kLever) | Bit(H::kKnob) | Bit(H::kBar),                   0.45},
  {TaskKind::kBottle,        "bottle",          {0.3, 0.46},  {0.1, 0.3},   5,  0, 0,  {0.34, 0.55}, 0,                                                         0.15},
  {TaskKind::kCabinet,       "cabinet",         {0.6, 1.35},  {0.0, 0.03},  3,  2, 5,  {0.2, 0.3},   Bit(H::kBar) | Bit(H::kKnob) | Bit(H::kRing) | Bit(H::kRecessed), 0.45},
  {TaskKind::kPen,           "pen",             {4.5, 6.0},   {0.3, 0.5},   3,  2, 6,  {0.27, 0.36}, 0,                                                         0.3},
  {TaskKind::kPressureCooker,"pressure-cooker", {1.15, 1.5},  {0.08, 0.2},  2,  0, 0,  {0.2, 0.28},  Bit(H::kBar) | Bit(H::kKnob) | Bit(H::kTBar),                    0.6},
  {TaskKind::kCoffeeMachine, "coffee-machine",  {0.62, 0.95}, {0.02, 0.12}, 3,  1, 6,  {0.26, 0.36}, Bit(H::kKnob) | Bit(H::kLever) | Bit(H::kButton),                0.5},
  {TaskKind::kWindow,        "window",          {0.65, 1.5},  {0.0, 0.02},  3,  1, 4,  {0.45, 0.6},  Bit(H::kLever) | Bit(H::kTBar) | Bit(H::kKnob),                  0.55},
  {TaskKind::kLamp,          "lamp",            {0.5, 0.85},  {0.02, 0.1},  4,  0, 0,  {0.3, 0.5},   Bit(H::kKnob) | Bit(H::kButton),                                 0.25},
  {TaskKind::kSafe,          "safe",            {0.75, 1.1},  {0.01, 0.05}, 2,  9, 12, {0.07, 0.12}, Bit(H::kTBar) | Bit(H::kLever) | Bit(H::kRing),                  0.5},
  {TaskKind::kGeneric,       "",                {0.7, 1.5},   {0.02, 0.1},  1,  0, 0,  {0.4, 0.6},   Bit(H::kBar) | Bit(H::kKnob) | Bit(H::kLever),                   0.4},
}};
// clang-format on

constexpr std::array<std::string_view, 10> kCatalog = {
    "microwave",       "door",           "bottle", "cabinet", "pen",
    "pressure-cooker", "coffee-machine", "window", "lamp",    "safe"};

const TaskSpec& SpecFor(TaskKind kind) {
  return kSpecs[static_cast<size_t>(kind)];
}

double Draw(Rng& rng, Range r) { return rng.Uniform(r.lo, r.hi); }

// Household objects are mostly neutral (white, black, steel, wood, cream);
// the rest take any hue. Either way value and saturation vary widely.
Color NeutralColor(Rng& rng) {
  switch (rng.Int(0, 4)) {
    case 0:
      return Hsv(rng.Uniform(0, 360), rng.Uniform(0, 0.05),
                 rng.Uniform(0.86, 0.98));
    case 1:
      return Hsv(rng.Uniform(0, 360), rng.Uniform(0, 0.08),
                 rng.Uniform(0.08, 0.22));
    case 2:
      return Hsv(rng.Uniform(190, 230), rng.Uniform(0, 0.08),
                 rng.Uniform(0.5, 0.8));
    case 3:
      return Hsv(rng.Uniform(18, 38), rng.Uniform(0.4, 0.75),
                 rng.Uniform(0.3, 0.75));
    default:
      return Hsv(rng.Uniform(35, 55), rng.Uniform(0.1, 0.25),
                 rng.Uniform(0.8, 0.95));
  }
}

Color ChromaticColor(Rng& rng) {
  return Hsv(rng.Uniform(0, 360), rng.Uniform(0.35, 0.95),
             rng.Uniform(0.3, 0.95));
}

Color AnyColor(Rng& rng, double neutral) {
  return rng.Chance(neutral) ? NeutralColor(rng) : ChromaticColor(rng);
}

// A colour that stands out from `base`: another random colour, pushed away
// in brightness when the two would be too close to tell apart.
Color Contrasting(Rng& rng, const Color& base, double neutral) {
  Color c = AnyColor(rng, neutral);
  if (std::fabs(Luma(c) - Luma(base)) < 50 && cv::norm(c - base) < 120) {
    c = Luma(base) > 128 ? Shade(c, 0.45) : Mix(c, Color(255, 255, 255), 0.55);
  }
  return c;
}

Texture RandomTexture(Rng& rng, const Color& base, double plain_chance,
                      bool wood_like) {
  Texture t;
  t.scale = rng.Uniform(0.03, 0.11);
  t.angle_deg = rng.Chance(0.5) ? rng.Int(0, 3) * 45.0 : rng.Uniform(0, 180);
  t.color = rng.Chance(0.5) ? Shade(base, rng.Chance(0.5) ? 0.6 : 1.45)
                            : Contrasting(rng, base, 0.3);
  if (wood_like && rng.Chance(0.6)) {
    t.pattern = Pattern::kWood;
    t.color = Shade(base, 0.7);
    t.angle_deg = rng.Chance(0.5) ? 90.0 : 0.0;
    t.scale = rng.Uniform(0.02, 0.05);
  } else if (!rng.Chance(plain_chance)) {
    t.pattern =
        static_cast<Pattern>(rng.Int(1, static_cast<int>(Pattern::kCount) - 1));
  }
  return t;
}

std::string RandomBrand(Rng& rng) {
  static constexpr std::string_view kOnsets[] = {
      "B", "C", "D", "F", "G",  "H",  "K",  "L",  "M",  "N",  "P",  "R",
      "S", "T", "V", "Z", "BR", "KR", "ST", "TR", "PL", "GR", "QU", "X"};
  static constexpr std::string_view kVowels[] = {"A",  "E", "I", "O", "U",
                                                 "AI", "O", "A", "E", "Y"};
  static constexpr std::string_view kCodas[] = {"",  "",  "N", "X",   "R",
                                                "S", "K", "M", "TEC", "LO"};
  std::string out;
  const int syllables = rng.Int(2, 3);
  for (int i = 0; i < syllables; ++i) {
    out += rng.Pick(kOnsets);
    out += rng.Pick(kVowels);
  }
  out += rng.Pick(kCodas);
  if (rng.Chance(0.5)) {  // mixed case, as many brands are printed
    for (size_t i = 1; i < out.size(); ++i) {
      out[i] =
          static_cast<char>(std::tolower(static_cast<unsigned char>(out[i])));
    }
  }
  return out;
}

std::string RandomModel(Rng& rng) {
  std::string out;
  const int letters = rng.Int(1, 3);
  for (int i = 0; i < letters; ++i)
    out += static_cast<char>('A' + rng.Int(0, 25));
  if (rng.Chance(0.6)) out += '-';
  out += std::to_string(rng.Int(10, 9999));
  return out;
}

Label RandomLabel(Rng& rng, const Color& ground) {
  static constexpr int kFonts[] = {
      cv::FONT_HERSHEY_SIMPLEX,        cv::FONT_HERSHEY_PLAIN,
      cv::FONT_HERSHEY_DUPLEX,         cv::FONT_HERSHEY_COMPLEX,
      cv::FONT_HERSHEY_TRIPLEX,        cv::FONT_HERSHEY_COMPLEX_SMALL,
      cv::FONT_HERSHEY_SCRIPT_SIMPLEX, cv::FONT_HERSHEY_SCRIPT_COMPLEX};
  Label label;
  label.brand = RandomBrand(rng);
  label.model = RandomModel(rng);
  label.font = rng.Pick(kFonts);
  if (rng.Chance(0.2)) label.font |= cv::FONT_ITALIC;
  label.background = rng.Chance(0.5) ? ground : AnyColor(rng, 0.5);
  label.ink = rng.Chance(0.6) ? ContrastInk(label.background)
                              : Contrasting(rng, label.background, 0.2);
  label.pos = {rng.Uniform(0.3, 0.7), rng.Uniform(0.3, 0.7)};
  label.size = rng.Uniform(0.8, 1.25);
  return label;
}

HandleStyle PickHandle(Rng& rng, uint32_t allowed) {
  if (allowed == 0) return HandleStyle::kBar;
  for (;;) {
    const int h = rng.Int(0, static_cast<int>(HandleStyle::kCount) - 1);
    if (allowed & (1u << h)) return static_cast<HandleStyle>(h);
  }
}

// Brightness drift of up to `levels`, plus a level of tint per channel (a
// larger per-channel drift would visibly shift the hue of greys).
Color Jitter(Rng& rng, const Color& c, double levels) {
  const double common = rng.Symmetric(levels);
  return Color(std::clamp(c[0] + common + rng.Symmetric(1.0), 0.0, 255.0),
               std::clamp(c[1] + common + rng.Symmetric(1.0), 0.0, 255.0),
               std::clamp(c[2] + common + rng.Symmetric(1.0), 0.0, 255.0));
}

}  // namespace

std::span<const std::string_view> CatalogTasks() { return kCatalog; }

TaskKind TaskKindFromName(std::string_view task) {
  for (const TaskSpec& spec : kSpecs) {
    if (!spec.name.empty() && spec.name == task) return spec.kind;
  }
  return TaskKind::kGeneric;
}

Appearance RandomAppearance(std::string_view task, uint64_t instance_seed) {
  const TaskSpec& spec = SpecFor(TaskKindFromName(task));
  // The task name salts the seed: instance 7 of "door" and of "safe" differ.
  uint64_t salt = 0;
  for (char c : task) salt = salt * 131 + static_cast<unsigned char>(c);
  Rng rng(MixSeed(instance_seed, salt));
  Rng colours = rng.Fork(1), words = rng.Fork(2), shape = rng.Fork(3);

  Appearance a;
  a.task = std::string(task);
  a.kind = spec.kind;
  a.detail_seed = rng.Fork(4).Next();
  a.aspect = Draw(shape, spec.aspect);
  a.corner = Draw(shape, spec.corner);
  a.body_variant = shape.Int(0, spec.variants - 1);
  a.part_count = shape.Int(spec.parts_lo, spec.parts_hi);
  a.split = Draw(shape, spec.split);
  a.handle = PickHandle(shape, spec.handles);
  a.handle_size = shape.Uniform(0.8, 1.25);
  a.hinge_left = shape.Chance(0.5);
  a.cap = static_cast<CapStyle>(
      shape.Int(0, static_cast<int>(CapStyle::kCount) - 1));

  const bool neutral_body = colours.Chance(spec.neutral);
  a.body = neutral_body ? NeutralColor(colours) : ChromaticColor(colours);
  a.panel = colours.Chance(0.35) ? Shade(a.body, colours.Uniform(0.55, 1.35))
                                 : Contrasting(colours, a.body, 0.5);
  a.trim = colours.Chance(0.5) ? Shade(a.body, colours.Uniform(0.4, 0.8))
                               : NeutralColor(colours);
  a.accent = Contrasting(colours, a.panel, 0.5);
  a.glass = Hsv(colours.Uniform(0, 360), colours.Uniform(0.1, 0.6),
                colours.Uniform(0.12, 0.4));
  const bool woody = Luma(a.body) > 60 && a.body[2] > a.body[0] * 1.3;
  a.body_texture = RandomTexture(colours, a.body, 0.5, woody);
  a.panel_texture = RandomTexture(colours, a.panel, 0.3, false);

  a.label = RandomLabel(words, a.panel);
  a.logo.shape = static_cast<LogoShape>(
      words.Int(1, static_cast<int>(LogoShape::kCount) - 1));
  a.logo.color = Contrasting(colours, a.label.background, 0.2);
  a.logo.pos = {words.Uniform(0.2, 0.8), words.Uniform(0.2, 0.8)};
  a.logo.size = words.Uniform(0.7, 1.3);
  return a;
}

Appearance LookAlike(const Appearance& base, uint64_t seed) {
  Rng rng(MixSeed(base.detail_seed, seed ^ 0x4c4f4f4b414c494bULL));
  Appearance a = base;
  // Same model off the same line: a few levels of colour drift and a
  // fraction of a percent of tolerance, nothing a glance would notice.
  for (Color* c : {&a.body, &a.panel, &a.trim, &a.accent, &a.glass,
                   &a.label.ink, &a.label.background, &a.logo.color}) {
    *c = Jitter(rng, *c, 3.0);
  }
  a.aspect *= 1.0 + rng.Symmetric(0.004);
  a.split += rng.Symmetric(0.003);
  a.label.pos += cv::Point2d(rng.Symmetric(0.004), rng.Symmetric(0.004));
  a.logo.pos += cv::Point2d(rng.Symmetric(0.004), rng.Symmetric(0.004));
  // Usage leaves one or two small marks that distinguish the twins.
  const int marks = rng.Int(1, 2);
  for (int i = 0; i < marks; ++i) {
    Mark m;
    m.kind = static_cast<Mark::Kind>(rng.Int(0, 2));
    m.pos = {rng.Uniform(0.15, 0.85), rng.Uniform(0.15, 0.85)};
    m.size = rng.Uniform(0.03, 0.06);
    m.angle_deg = rng.Uniform(0, 180);
    m.color = m.kind == Mark::kSticker
                  ? ChromaticColor(rng)
                  : Shade(a.body, rng.Chance(0.5) ? 0.6 : 1.4);
    a.marks.push_back(m);
  }
  return a;
}

}  // namespace iom::sim
