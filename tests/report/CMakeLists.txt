# The report and the main job, end to end through the real executable.
#  - test_report (label report): the report of a small run folder made with the point driver
#    (seconds), its sections, and headless Chromium rendering it without console errors.
#  - test_pipeline_run (label pipeline-slow, about 5-10 min on 2 cores, so not in the default
#    suite: run it with `ctest -L pipeline`): `soilprobe run --quick` killed, resumed, rerun.
soilprobe_add_test(test_report LABEL report SOURCES test_report.cpp)
add_dependencies(test_report soilprobe)
soilprobe_add_test(test_pipeline_run LABEL pipeline-slow TIMEOUT 1800 SOURCES test_pipeline_run.cpp)
add_dependencies(test_pipeline_run soilprobe)
