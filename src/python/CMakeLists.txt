# The Python module `ibvs` (pybind11 from Debian, for Debian's /usr/bin/python3, which has numpy):
# build/python/ibvs.cpython-*.so, imported with PYTHONPATH=build/python (src/python/README.md). The static libraries it links are position-independent (CMakeLists.txt).
set(PYBIND11_FINDPYTHON ON)
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(ibvs_python NO_EXTRAS ibvs_module.cpp)  # no LTO: its notes are not warnings to keep
set_target_properties(ibvs_python PROPERTIES OUTPUT_NAME ibvs
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(ibvs_python PRIVATE ibvs_sim ibvs_batch)
