# The Python module `cablekit` (docs/python.md): pybind11 bindings of the library, tested by
# pytest through ctest. Built with -DCABLEKIT_BUILD_PYTHON=ON.
# Debian's interpreter, which python3-numpy and python3-pytest belong to, unless told otherwise.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimisation (slow to build, and its link-time warnings).
pybind11_add_module(cablekit_python MODULE NO_EXTRAS cablekit_module.cpp)
set_target_properties(cablekit_python PROPERTIES OUTPUT_NAME cablekit
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/module)
target_link_libraries(cablekit_python PRIVATE cablekit::cablekit cablekit::json cablekit_warnings)
# The type stubs beside the module, where type checkers and editors look for them.
add_custom_command(TARGET cablekit_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/cablekit.pyi
          ${CMAKE_CURRENT_BINARY_DIR}/module/cablekit.pyi)

if(BUILD_TESTING)
  # pytest exits 0 when every test passed, 1 on failures, 5 when it collected no test: only 0
  # passes, so a suite that silently stops collecting fails too.
  add_test(NAME python.pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}/module;CABLEKIT_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/tests;CABLEKIT_CLI=$<TARGET_FILE:cablekit_cli>;PYTHONDONTWRITEBYTECODE=1")
endif()
