add_library(iom_jobs job_runner.cc)
target_link_libraries(iom_jobs PUBLIC iom_store iom_proto PRIVATE spdlog::spdlog)

iom_test(jobs_test
  SOURCES test/job_runner_test.cc
  LIBS iom_jobs
  LABELS unit)
