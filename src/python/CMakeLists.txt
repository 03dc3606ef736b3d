# The Python package `ibvs` (pybind11 from Debian, for Debian's /usr/bin/python3, which has
# numpy): the compiled core build/python/ibvs/_core.cpython-*.so next to copies of the package's
# Python files (ibvs/*.py, *.pyi, py.typed), so that PYTHONPATH=build/python imports the same
# package that `pip install ./src/python` installs (src/python/README.md; setup.py builds this
# target). The static libraries it links are position-independent (CMakeLists.txt).
set(PYBIND11_FINDPYTHON ON)
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
set(IBVS_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/ibvs)
pybind11_add_module(ibvs_python NO_EXTRAS ibvs_module.cpp)  # no LTO: its notes are not warnings to keep
set_target_properties(ibvs_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${IBVS_PYTHON_PACKAGE_DIR})
target_link_libraries(ibvs_python PRIVATE ibvs_sim ibvs_batch)

# The package's Python files, copied when they change.
file(GLOB IBVS_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ibvs/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/ibvs/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/ibvs/py.typed)
set(IBVS_PYTHON_COPIES)
foreach(src ${IBVS_PYTHON_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${IBVS_PYTHON_PACKAGE_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy ${src} ${IBVS_PYTHON_PACKAGE_DIR}/${name}
                     DEPENDS ${src} VERBATIM)
  list(APPEND IBVS_PYTHON_COPIES ${IBVS_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(ibvs_python_files ALL DEPENDS ${IBVS_PYTHON_COPIES})
add_dependencies(ibvs_python ibvs_python_files)
