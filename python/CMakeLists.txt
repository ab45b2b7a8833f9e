# The Python module `artvs` (pybind11): backbones, servoing methods, the IBVS law, the simulator and the report,
# for Debian's own Python 3. Built with the default target when pybind11 (Debian: pybind11-dev) and the Python
# headers (python3-dev) are found; skipped with a message otherwise.

# Debian's interpreter, never a pyenv or virtualenv python3 that comes first on PATH (it lacks Debian's numpy and
# pytest, and its ABI may differ from the headers in /usr/include).
set(ARTVS_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python 3 the module is built for and tested with")
option(ARTVS_BUILD_PYTHON "Build the Python module artvs (pybind11-dev, python3-dev)" ON)
if(NOT ARTVS_BUILD_PYTHON)
  return()
endif()
if(ARTVS_SANITIZE)
  # An extension built with ASan only loads into a python3 started with LD_PRELOAD=libasan; not worth it here.
  message(STATUS "Python module artvs: not built with ARTVS_SANITIZE (ASan extensions need a preloaded runtime)")
  return()
endif()

set(Python3_EXECUTABLE ${ARTVS_PYTHON_EXECUTABLE})
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(WARNING "Python module artvs not built: no Python 3 headers for ${ARTVS_PYTHON_EXECUTABLE} "
                  "(Debian: apt-get install python3-dev)")
  return()
endif()
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(WARNING "Python module artvs not built: pybind11 not found (Debian: apt-get install pybind11-dev)")
  return()
endif()
# Where `cmake --install` puts the module, relative to the prefix: a folder on Debian's sys.path for that prefix,
# lib/python3/dist-packages for /usr (Debian's own modules), lib/python3.X/dist-packages for /usr/local and others
# (Debian's python3 reads /usr/local/lib/python3.X/dist-packages, not /usr/local/lib/python3/dist-packages).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(artvs_python_site lib/python3/dist-packages)
else()
  set(artvs_python_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(ARTVS_PYTHON_INSTALL_DIR ${artvs_python_site} CACHE STRING "Install folder of the Python module artvs")
message(STATUS "Python module artvs: pybind11 ${pybind11_VERSION} for ${Python3_EXECUTABLE} (${Python3_VERSION}), "
               "installed to ${ARTVS_PYTHON_INSTALL_DIR}")

# NO_EXTRAS: no link-time optimisation (the libraries it links are not LTO objects) and no stripping.
pybind11_add_module(artvs_python MODULE NO_EXTRAS artvs_bindings.cpp)
set_target_properties(artvs_python PROPERTIES OUTPUT_NAME artvs LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(artvs_python PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
target_compile_definitions(artvs_python PRIVATE ARTVS_PYTHON_VERSION="${PROJECT_VERSION}")
target_link_libraries(artvs_python PRIVATE artvs)
install(TARGETS artvs_python LIBRARY DESTINATION ${ARTVS_PYTHON_INSTALL_DIR})

if(ARTVS_BUILD_TESTS)
  # The top level enables testing after this folder; ctest needs it here too to see these tests.
  enable_testing()
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE artvs_pytest_missing
                  OUTPUT_QUIET ERROR_QUIET)
  if(artvs_pytest_missing)
    message(WARNING "Python binding tests not registered: ${Python3_EXECUTABLE} lacks pytest or numpy "
                    "(Debian: apt-get install python3-pytest python3-numpy)")
    return()
  endif()
  # Two ctest entries: the tests that need nothing but the build, and those that read ../shared (fixtures), which
  # skip (visibly; ctest reports the entry as skipped) where it is absent and fail under CI=true.
  set(artvs_pytest ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set(artvs_pytest_env PYTHONPATH=$<TARGET_FILE_DIR:artvs_python> PYTHONDONTWRITEBYTECODE=1
                       ARTVS_CLI=$<TARGET_FILE:artvs_cli> ARTVS_SHARED_DIR=${ARTVS_SHARED_DIR}
                       ARTVS_SOURCE_DIR=${PROJECT_SOURCE_DIR} OMP_WAIT_POLICY=PASSIVE)
  add_test(NAME Python.Bindings COMMAND ${artvs_pytest} -m "not shared")
  add_test(NAME Python.BindingsWithFixtures COMMAND ${artvs_pytest} -m shared)
  set_tests_properties(Python.Bindings Python.BindingsWithFixtures PROPERTIES ENVIRONMENT "${artvs_pytest_env}"
                       TIMEOUT 600)
  set_tests_properties(Python.BindingsWithFixtures PROPERTIES SKIP_REGULAR_EXPRESSION "shared/ not present")
endif()
