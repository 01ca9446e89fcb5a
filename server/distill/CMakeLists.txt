add_library(iom_distill distiller.cc)
target_link_libraries(iom_distill PUBLIC iom_proto PRIVATE iom_vlm)

iom_test(distill_test
  SOURCES test/distiller_test.cc
  LIBS iom_distill
  LABELS unit)
