# Simulated camera frames for iom-sim: per-instance appearances and
# per-encounter rendering (README in render.h / appearance.h).
add_library(iom_sim_render
  appearance.cc
  objects.cc
  objects_boxes.cc
  objects_openings.cc
  objects_round.cc
  painter.cc
  parts.cc
  patterns.cc
  render.cc
  rng.cc
  scratch.cc
  scene.cc
)
target_link_libraries(iom_sim_render PUBLIC ${IOM_OPENCV_LIBS} iom_proto)
target_include_directories(iom_sim_render PUBLIC ${OpenCV_INCLUDE_DIRS})

add_executable(iom-sim-render render_tool.cc)
target_link_libraries(iom-sim-render PRIVATE iom_sim_render CLI11::CLI11)

iom_test(sim_render_test
  SOURCES test/appearance_test.cc test/objects_test.cc test/render_test.cc
  LIBS iom_sim_render Threads::Threads
  LABELS unit)
