add_library(iom_memory
  memory_service.cc
  recall_flow.cc
  encounter_flow.cc
  encounter_commit.cc
  instances.cc
  distill_job.cc
  key_view_job.cc
  key_view_gate.cc
  frames.cc
  procedure_decision.cc
  instance_state.cc
  task_catalog.cc
  inspect.cc
  recall_log.cc
)
target_link_libraries(iom_memory
  PUBLIC iom_proto iom_store iom_recog iom_distill iom_jobs nlohmann_json::nlohmann_json
  PRIVATE iom_vlm spdlog::spdlog)

iom_test(memory_test
  SOURCES test/procedure_decision_test.cc test/memory_service_test.cc
  LIBS iom_memory iom_replies iom_test_support
  LABELS unit)
