# The report and the main job, end to end through the real executable.
#  - test_report (label report): the report of a small run folder made with the point driver
#    (seconds), its sections, and headless Chromium rendering it without console errors.
soilprobe_add_test(test_report LABEL report SOURCES test_report.cpp)
add_dependencies(test_report soilprobe)
