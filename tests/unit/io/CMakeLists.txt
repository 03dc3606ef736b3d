# The output folder's lock (io/folder_lock.hpp) and OutputDir under it; the other writer is a
# forked child (support/lock_holder.hpp).
ibvs_add_test(test_io SOURCES test_folder_lock.cpp LIBS ibvs_io LABELS unit)
target_include_directories(test_io PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(test_io PRIVATE IBVS_TEST_IO_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
