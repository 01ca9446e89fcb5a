add_library(iom_policy sequencer.cc encoding.cc labeller.cc)
target_link_libraries(iom_policy PUBLIC iom_proto)

add_executable(iom-label label_main.cc)
target_link_libraries(iom-label PRIVATE iom_policy CLI11::CLI11)

iom_test(policy_test
  SOURCES test/sequencer_test.cc test/encoding_test.cc test/labeller_test.cc
  LIBS iom_policy
  LABELS unit)
