# iom_recog: instance recognition (the key φ(x), the index, unknown
# detection). OpenCV, Eigen and hnswlib stay behind this library: its public
# headers use plain std types only.
add_library(iom_recog
  cv_image.cc
  decision.cc
  embedder.cc
  evidence.cc
  features.cc
  view_cache.cc
  view_state.cc
  vote_index.cc
  image.cc
  index.cc
  index_codec.cc
  index_file.cc
  key_view.cc
  key_view_policy.cc
  prepare.cc
  qr.cc
  recognizer.cc
  region.cc
  shape_cue.cc
  verify.cc
)
target_link_libraries(iom_recog
  PUBLIC iom_proto
  PRIVATE ${IOM_OPENCV_LIBS} Eigen3::Eigen Threads::Threads)
target_include_directories(iom_recog PRIVATE ${OpenCV_INCLUDE_DIRS})
# QR codes are read with zbar (Debian's OpenCV has no QR decoder).
target_link_libraries(iom_recog PRIVATE PkgConfig::ZBAR ZLIB::ZLIB)
target_include_directories(iom_recog SYSTEM PRIVATE /usr/include/hnswlib)
# hnswlib 0.6.2's SSE prefetch reads one slot past a full upper-layer link
# list (inside malloc's rounding, so harmless in a release build, but ASan
# rightly stops there). Under ASan the index is built without the manual
# vectorization; the search results are the same, only slower.
if(IOM_SANITIZE MATCHES "address")
  set_source_files_properties(index.cc PROPERTIES
    COMPILE_DEFINITIONS NO_MANUAL_VECTORIZATION)
endif()

iom_test(recog_test
  SOURCES
    test/decision_test.cc
    test/image_test.cc
    test/index_test.cc
    test/index_snapshot_test.cc
    test/key_view_test.cc
    test/key_view_policy_test.cc
    test/vote_index_test.cc
    test/compact_view_test.cc
    test/onnx_test.cc
    test/prepare_test.cc
    test/recognizer_test.cc
    test/recognizer_index_test.cc
    test/region_test.cc
    test/shape_cue_test.cc
    test/test_images.cc
  LIBS iom_recog ${IOM_OPENCV_LIBS} opencv_objdetect Threads::Threads
  LABELS unit)
if(TARGET recog_test)
  target_include_directories(recog_test PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
