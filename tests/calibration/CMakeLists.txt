soilprobe_add_test(test_calibration LABEL calibration
  SOURCES test_covariance.cpp test_envelope_fit.cpp test_power_laws.cpp
          test_second_order_work.cpp test_superposition_yield.cpp
  LIBS soilprobe_calibration)
soilprobe_add_test(test_law_calibration LABEL calibration
  SOURCES test_law_calibration.cpp
  LIBS soilprobe_calibration)
# The command tests run the real executable.
soilprobe_add_test(test_calibrate_command LABEL calibration
  SOURCES test_calibrate_command.cpp
  LIBS soilprobe_calibration)
add_dependencies(test_calibrate_command soilprobe)
