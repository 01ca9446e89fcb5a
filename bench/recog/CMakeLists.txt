if(NOT IOM_BUILD_BENCH)
  return()
endif()
add_executable(iom-recog-bench
  accuracy.cc
  calibrate.cc
  dataset.cc
  gallery.cc
  latency.cc
  main.cc
  metrics.cc
  scale.cc
  sim.cc
)
target_link_libraries(iom-recog-bench PRIVATE iom_recog iom_sim_render
  ${IOM_OPENCV_LIBS}
  Eigen3::Eigen nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
target_include_directories(iom-recog-bench PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(iom-recog-bench PRIVATE
  IOM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The calibration protocol's choices on hand-made evidence (no images).
iom_test(recog_bench_test
  SOURCES test/calibrate_test.cc calibrate.cc metrics.cc
  LIBS iom_recog Eigen3::Eigen
  LABELS unit)
