ibvs_add_test(test_disturbance
  SOURCES test_gust.cpp test_dryden.cpp test_wind_field.cpp test_drag.cpp
  LIBS ibvs_disturbance
  LABELS unit)
