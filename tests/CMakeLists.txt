find_package(GTest REQUIRED)
include(GoogleTest)

# One file per stage; test meshes made in code live in test_meshes.hpp.
add_executable(aer_tests
  test_meshes.cpp
  test_mesh.cpp
  test_io.cpp
  test_generate.cpp
  test_hierarchy.cpp
  test_bake.cpp
  test_adaptive.cpp
  test_grid_bake.cpp
  test_baselines.cpp
  test_render.cpp
  test_methods.cpp
  test_camera_controller.cpp
  test_render_face_colors.cpp
  test_evaluate.cpp
  test_web.cpp
  test_appearance.cpp
)
target_link_libraries(aer_tests PRIVATE aer_core aer_gl GTest::gtest GTest::gtest_main
                      OpenMP::OpenMP_CXX  # test_adaptive.cpp bakes with one thread and with two
                      PkgConfig::EPOXY  # test_render_face_colors.cpp draws into its own framebuffer
                      meshoptimizer::meshoptimizer  # test_web.cpp decodes the .glb
                      ${CMAKE_DL_LIBS})  # test_io.cpp interposes fsync (dlsym RTLD_NEXT)
# White-box tests of internal helpers (src/common) besides the public headers.
target_include_directories(aer_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
# Unity sources, as for the aer binary (CMakeLists.txt): gtest's templates compiled once per batch
# (the suite's 16 files 49 s of a 2-core Release build, now 29 s). Each file's tests and helpers
# live in a namespace of its own (aer::adaptive_test, ...).
set_target_properties(aer_tests PROPERTIES UNITY_BUILD ON)
# The tests' own code at -O1 in every tree (the library they test keeps its build type's flags):
# gtest's and the checks' templates at -O3 took twice as long to compile (28 s against 15 s for
# one batch), and the suite ran no slower.
target_compile_options(aer_tests PRIVATE -O1)
target_compile_definitions(aer_tests PRIVATE AER_BINARY="$<TARGET_FILE:aer>"
                           AER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(aer_tests aer)
# The EvaluateAdaptive tests read two evals of the generated models (adaptiveEval in
# test_evaluate.cpp), made once per build by the fixture's two setup tests, one a model, so that
# CTest runs them side by side before any reader and none of the readers computes them again.
gtest_discover_tests(aer_tests TEST_FILTER "-EvaluateAdaptive.*:EvaluateAdaptiveCache.*"
                     DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
gtest_discover_tests(aer_tests TEST_FILTER "EvaluateAdaptive.*" DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED adaptive_eval)
foreach(model Terrain ReliefSphere)
  add_test(NAME EvaluateAdaptiveCache.${model}
           COMMAND aer_tests --gtest_filter=EvaluateAdaptiveCache.${model})
  set_tests_properties(EvaluateAdaptiveCache.${model} PROPERTIES FIXTURES_SETUP adaptive_eval
                       TIMEOUT 600 COST 45)
endforeach()

# COST: about the seconds each long test takes under the sanitizers, so that a first run (a clean
# clone, no CTest cost data yet) starts them first instead of leaving them for a one-core tail.

# The command line, end to end: exit codes and messages of the real binary.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:aer>)
set_tests_properties(cli PROPERTIES TIMEOUT 600 COST 80)

# Bad input (issue 10): every file of tests/data/bad through info, bake and render, damaged and
# stale .aer files, outputs that cannot be written, no EGL.
add_test(NAME bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.sh $<TARGET_FILE:aer>
                                ${PROJECT_SOURCE_DIR})
set_tests_properties(bad_input PROPERTIES TIMEOUT 900 COST 75)

# The viewer, end to end: errors before a window opens, then scripted screenshots under xvfb-run
# (Mesa) compared with aer render for the same camera file. Skipped (77) without xvfb-run.
if(TARGET aer-view)
  add_test(NAME viewer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh $<TARGET_FILE:aer-view> $<TARGET_FILE:aer>)
  set_tests_properties(viewer PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77 COST 60)
  if(PYTHON_EXECUTABLE)  # Debian's python3, with numpy and GDAL's bindings, reads the screenshots
    set_property(TEST viewer PROPERTY ENVIRONMENT "AER_TEST_PYTHON=${PYTHON_EXECUTABLE}")
  endif()
endif()

# The installed package (issue 17): cmake --install, then examples/ built against it by CMake and
# by pkg-config, and run. Not in sanitizer builds: their static libraries need the sanitizer
# runtime at the consumer's link.
if(NOT AER_SANITIZE)
  add_test(NAME package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR}
                                ${PROJECT_SOURCE_DIR})
  set_tests_properties(package PROPERTIES TIMEOUT 900 COST 10)
endif()

# The Python module (issue 17), with pytest from Debian's python3.
if(TARGET aer_python)
  add_test(NAME python COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES TIMEOUT 900 COST 15 ENVIRONMENT
                       "PYTHONPATH=${PROJECT_BINARY_DIR}/python;AER_BINARY=$<TARGET_FILE:aer>")
endif()

# DEM rasters (issues 26, 27; SPEC §10): GeoTIFFs and others made in the test with GDAL, read by
# aer itself; its hillshades straight down against gdaldem's own output, planes against the
# formula, CRS handling, bad rasters (Debian's gdal-bin and python3-gdal).
if(PYTHON_EXECUTABLE)
  add_test(NAME dem_gdaldem COMMAND ${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/dem_test.py
                                    $<TARGET_FILE:aer>)
  set_tests_properties(dem_gdaldem PROPERTIES TIMEOUT 300 COST 80)
endif()

# The web export (issue 16): the viewer's JavaScript against the C++ (shared weight vectors), the
# .glb files through the Khronos validator, and the page in headless Chromium against aer render.
# node, the npm packages of web/package.json and chromium come from scripts/install-deps.sh;
# without them these tests fail and say so.
find_program(AER_NODE NAMES node nodejs)
if(AER_NODE)
  add_test(NAME web_js COMMAND ${AER_NODE} --test ${PROJECT_SOURCE_DIR}/web/test/)
  add_test(NAME gltf_validator COMMAND ${AER_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/validate_gltf.mjs
                                       $<TARGET_FILE:aer> ${CMAKE_CURRENT_BINARY_DIR}/gltf_validator)
  set_tests_properties(web_js gltf_validator PROPERTIES TIMEOUT 600)
else()
  add_test(NAME web_js COMMAND ${CMAKE_COMMAND} -E echo "node not found: run make deps")
  set_tests_properties(web_js PROPERTIES WILL_FAIL ON)
endif()
# Not under the sanitizers: the browser is the slow part, and the export it opens is the one
# test_web.cpp and gltf_validator run there.
if(NOT AER_SANITIZE)
  set(AER_TEST_PYTHON ${PYTHON_EXECUTABLE})
  if(NOT AER_TEST_PYTHON)
    set(AER_TEST_PYTHON python3)
  endif()
  add_test(NAME browser COMMAND ${AER_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/web/test_browser.py
                                $<TARGET_FILE:aer> ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(browser PROPERTIES TIMEOUT 900 COST 40)
endif()
