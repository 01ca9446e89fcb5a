// Internal drawing checks: every part of every object stays on the canvas
// the renderer allocates for it (ObjectExtent), in every state.
#include "robot/sim/render/objects.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace iom::sim {
namespace {

TEST(ObjectsTest, DrawingStaysWithinTheExtent) {
  const std::vector<RenderState> states = {
      {},
      {.open = 0.5, .turn = 0.3, .lift = 0.5},
      {.open = 1.0,
       .turn = -0.5,
       .lift = 1.0,
       .released = true,
       .light_on = true},
  };
  std::vector<std::string> tasks(CatalogTasks().begin(), CatalogTasks().end());
  tasks.push_back("toaster");
  constexpr double kUnit = 100.0,
                   kMargin = 4.0;  // a canvas far larger than needed
  for (const std::string& task : tasks) {
    for (uint64_t seed = 0; seed < 6; ++seed) {
      const Appearance a = RandomAppearance(task, seed);
      for (const RenderState& s : states) {
        const cv::Size size(static_cast<int>((a.aspect + 2 * kMargin) * kUnit),
                            static_cast<int>((1 + 2 * kMargin) * kUnit));
        cv::Mat image(size, CV_8UC3, cv::Scalar::all(0));
        cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
        Painter p(&image, &mask, {kMargin * kUnit, kMargin * kUnit}, kUnit);
        DrawObject(p, a, s);
        const cv::Rect drawn = cv::boundingRect(mask);
        ASSERT_FALSE(drawn.empty()) << task;
        const cv::Rect2d e = ObjectExtent(a, s);
        const cv::Rect allowed(static_cast<int>((e.x + kMargin) * kUnit) - 1,
                               static_cast<int>((e.y + kMargin) * kUnit) - 1,
                               static_cast<int>(e.width * kUnit) + 3,
                               static_cast<int>(e.height * kUnit) + 3);
        EXPECT_EQ(drawn & allowed, drawn)
            << task << " seed " << seed << " open " << s.open << " lift "
            << s.lift << ": drawn " << drawn << " allowed " << allowed;
      }
    }
  }
}

}  // namespace
}  // namespace iom::sim
