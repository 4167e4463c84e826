# Tests of the deal.II FE biaxial demo (label fem). Only with SOILPROBE_WITH_DEALII.
if(NOT SOILPROBE_WITH_DEALII)
  return()
endif()
soilprobe_add_test(test_fem LABEL fem
  SOURCES test_fem_elastic.cpp test_fem_newton.cpp test_fem_point_driver.cpp
          test_fem_localization.cpp test_fem_imperfection.cpp test_fem_command.cpp
  LIBS soilprobe_fem soilprobe_constitutive)
# The command-line and MPI tests run the real executable.
add_dependencies(test_fem soilprobe)
# ... and the UMAT-ABI test loads build/lib/libsoilprobe_umat.so through `umat:LIB.so:CMNAME`.
if(TARGET soilprobe_umat)
  add_dependencies(test_fem soilprobe_umat)
endif()
