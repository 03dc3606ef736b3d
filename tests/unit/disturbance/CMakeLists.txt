ibvs_add_test(test_disturbance
  SOURCES test_gust.cpp test_dryden.cpp test_wind_field.cpp test_drag.cpp test_air.cpp
  LIBS ibvs_disturbance ibvs_test_support
  LABELS unit)
