# Plug-in libraries the tests load (`controller.plugin`), built like an out-of-tree plug-in:
# against the headers only, nothing of the testbed linked in.
#   libexternal_classical_ibvs.so  the classical IBVS law of src/plugins/classical_ibvs under
#                                  the name external_classical_ibvs
#   libwrong_abi_plugin.so         reports another plug-in ABI version
#   libnot_a_plugin.so             has no entry points
set(IBVS_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
add_library(external_classical_ibvs MODULE external_classical_ibvs.cpp
            ${CMAKE_SOURCE_DIR}/src/plugins/classical_ibvs/classical_ibvs.cpp)
add_library(wrong_abi_plugin MODULE wrong_abi_plugin.cpp)
add_library(not_a_plugin MODULE not_a_plugin.cpp)
foreach(t external_classical_ibvs wrong_abi_plugin not_a_plugin)
  target_link_libraries(${t} PRIVATE Eigen3::Eigen)
  set_target_properties(${t} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IBVS_TEST_PLUGIN_DIR})
endforeach()
ibvs_add_test(test_plugin SOURCES test_param_block.cpp test_classical_ibvs.cpp
              test_plugin_scenarios.cpp LIBS ibvs_sim LABELS unit)
add_dependencies(test_plugin external_classical_ibvs wrong_abi_plugin not_a_plugin)
target_compile_definitions(test_plugin PRIVATE IBVS_TEST_PLUGIN_DIR="${IBVS_TEST_PLUGIN_DIR}")
