# ibvs_control: outer-loop interface, supervision (termination, landing, square-wave study),
# input transformation (3.23)–(3.24), roll/pitch limit adjustment (3.27)–(3.29), inner-loop
# attitude PD (3.38)–(3.41), mixer (2.14); and the NMPC and EMPC outer loops, which live next to
# their solvers (nmpc/, empc/: the sub-libraries ibvs_nmpc and ibvs_empc) but build here, on top
# of the outer-loop interface.
file(GLOB IBVS_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ibvs_control ${IBVS_CONTROL_SOURCES} nmpc/nmpc_outer_loop.cpp empc/empc_outer_loop.cpp)
foreach(sub nmpc empc)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
target_link_libraries(ibvs_control PUBLIC ibvs_common ibvs_nmpc ibvs_empc)
