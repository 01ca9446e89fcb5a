// Painter: anti-aliased drawing in model units onto a BGR image, optionally
// recording coverage in a mask, plus the colour arithmetic the object and
// scene drawing share.
//
// Model coordinates are in body heights (an object's body spans
// [0, aspect] x [0, 1]); a Painter maps them to pixels with an origin and a
// scale, so the same drawing code serves any output resolution. Textured
// fills anchor their pattern to the filled part, so a pattern moves with the
// door or drawer it is printed on.
//
// Ownership: borrows the image and mask, which must outlive it.
// Thread-safety: one Painter per thread; distinct images may be painted
// concurrently.
#ifndef IOM_ROBOT_SIM_RENDER_PAINTER_H_
#define IOM_ROBOT_SIM_RENDER_PAINTER_H_

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string_view>
#include <vector>

#include "robot/sim/render/appearance.h"

namespace iom::sim {

// BGR from hue in degrees, saturation and value in [0, 1].
Color Hsv(double hue_deg, double saturation, double value);
// Scales brightness; factors above 1 lighten.
Color Shade(const Color& c, double factor);
// Linear mix: t = 0 gives a, t = 1 gives b.
Color Mix(const Color& a, const Color& b, double t);
// Perceived brightness in [0, 255].
double Luma(const Color& c);
// A dark or light ink that reads well on `background`.
Color ContrastInk(const Color& background);

enum class Shading : uint8_t {
  kFlat,
  kCylinder,  // an upright cylinder lit from the front-left
  kTube,      // a lying cylinder (axis along x) lit from above
  kTopLight,  // brighter at the top
  kSphere,    // a radial highlight
};

struct Surface {
  Color color;
  Texture texture;
  Shading shading = Shading::kFlat;
};

using Poly = std::vector<cv::Point2d>;

// A rectangle, optionally with rounded corners (radius in model units).
Poly RectPoly(const cv::Rect2d& r, double radius = 0.0);
Poly EllipsePoly(cv::Point2d centre, cv::Size2d half_axes,
                 double angle_deg = 0.0, int points = 48);
// Rotates by angle_deg about pivot, then shifts.
Poly Transformed(const Poly& poly, cv::Point2d pivot, double angle_deg,
                 cv::Point2d shift = {0, 0});

class Painter {
 public:
  // `mask` may be null when coverage is not needed (backgrounds).
  Painter(cv::Mat* image, cv::Mat* mask, cv::Point2d origin_px, double unit_px);

  double unit_px() const { return unit_; }
  // The pixel rectangle drawn into so far (clipped to the image).
  cv::Rect touched() const { return touched_; }
  cv::Mat& image() { return *image_; }
  cv::Point2d ToPixel(cv::Point2d model) const {
    return origin_ + model * unit_;
  }

  void Fill(const Poly& poly, const Color& c);
  // A textured, shaded fill; `seed` places random pattern elements.
  void Fill(const Poly& poly, const Surface& surface, uint64_t seed);
  void Rect(const cv::Rect2d& r, const Color& c, double radius = 0.0) {
    Fill(RectPoly(r, radius), c);
  }
  void Circle(cv::Point2d centre, double radius, const Color& c) {
    Fill(EllipsePoly(centre, {radius, radius}), c);
  }
  void Outline(const Poly& poly, double width, const Color& c,
               bool closed = true);
  void Line(cv::Point2d a, cv::Point2d b, double width, const Color& c);
  // Fits `text` into `box` (keeping the font's proportions), centred.
  void Text(std::string_view text, const cv::Rect2d& box, int font,
            const Color& c);
  // Maps src (with its coverage mask) onto a quad given in model units,
  // corners ordered top-left, top-right, bottom-right, bottom-left.
  void Paste(const cv::Mat& src, const cv::Mat& src_mask,
             const std::array<cv::Point2d, 4>& quad);

 private:
  std::vector<cv::Point> Fixed(const Poly& poly) const;
  void FillRect(const Poly& rect, const Surface& surface, uint64_t seed);
  void Touch(const cv::Rect& r);

  cv::Mat* image_;
  cv::Mat* mask_;
  cv::Point2d origin_;
  double unit_;
  cv::Rect touched_;
};

// Draws `texture` over a tile (BGR8, already filled with the base colour).
// anchor_px is where the textured part's origin lies in tile pixels, so the
// pattern stays attached to the part; unit_px converts texture.scale.
void DrawPattern(cv::Mat& tile, cv::Point2d anchor_px, double unit_px,
                 const Texture& texture, uint64_t seed);
// Darkens and highlights a tile to suggest its 3-D form.
void ApplyShading(cv::Mat& tile, Shading shading);

// Blends src into dst (same size, BGR8) with alpha (8U, 255 = src).
void BlendInto(cv::Mat& dst, const cv::Mat& src, const cv::Mat& alpha);

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_RENDER_PAINTER_H_
