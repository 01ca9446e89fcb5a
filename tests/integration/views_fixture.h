// Helpers for the key-view, multi-frame and region tests: the COIL
// photographs in tests/data/coil, a cluttered frame with an object in it,
// and waiting for the work iomd does after an answer.
#ifndef IOM_TESTS_INTEGRATION_VIEWS_FIXTURE_H_
#define IOM_TESTS_INTEGRATION_VIEWS_FIXTURE_H_

#include <string>

#include "tests/integration/daemon_fixture.h"

namespace iom::testing {

// Bytes of tests/data/coil/<name>.png, e.g. Coil("obj5__0").
std::string Coil(const std::string& name);

// A 640x480 cluttered JPEG (a textured scene) with the 128x128 COIL image
// `name` pasted at (x, y).
std::string CoilInClutter(const std::string& name, int x, int y);

// A PNG of width x height, zero but for a filled rectangle.
std::string MaskPng(int width, int height, int x, int y, int w, int h);

class ViewsTest : public DaemonTest {
 protected:
  nlohmann::json Encounter(const std::string& first,
                           const std::vector<std::string>& frames,
                           const std::string& key) const;
  // Other objects the memory knows (the fronts of obj1, 5, 7 and 10), so
  // that a hit is judged against a gallery and not an empty store.
  void RegisterGallery();
  // Waits until the encounter's key_views job is done (or failed) and
  // answers the instance's key view count; -1 if it did not finish within
  // a minute (a stuck job, not a slow one).
  int WaitForKeyViews(int64_t encounter_id, int64_t instance_id);
  Reply RecallJpegs(const std::vector<std::string>& images);
};

}  // namespace iom::testing

#endif  // IOM_TESTS_INTEGRATION_VIEWS_FIXTURE_H_
