# ibvs_control: outer-loop interface and controllers, input transformation (3.23)–(3.24),
# roll/pitch limit adjustment (3.27)–(3.29), inner-loop attitude PD (3.38)–(3.41), mixer (2.14).
file(GLOB IBVS_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ibvs_control ${IBVS_CONTROL_SOURCES})
# Controller families live in their own sub-libraries (nmpc/, empc/).
foreach(sub nmpc empc)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
target_link_libraries(ibvs_control PUBLIC ibvs_common ibvs_nmpc ibvs_empc)
