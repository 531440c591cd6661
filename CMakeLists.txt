cmake_minimum_required(VERSION 3.25)
project(aer VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AER_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AER_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(AER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)
# Math functions need not set errno (nothing reads it): sqrt and the like then inline and their
# loops vectorise (the adaptive bake 2-3% faster), with the same results.
add_compile_options(-fno-math-errno)
if(AER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets in fuzz/ (clang only): every target is then instrumented for libFuzzer, ASan and
# UBSan. `make test-fuzz` builds them in their own build directory and runs fuzz/run.sh.
option(AER_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(AER_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "aer: AER_BUILD_FUZZERS needs clang (CXX=clang++-14); the fuzzers are not built")
  set(AER_BUILD_FUZZERS OFF)
endif()
if(AER_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# stb_image is third-party code with benign undefined behaviour (src/io/stb_image_impl.cpp): out of
# UBSan, still under ASan.
if(AER_SANITIZE OR AER_BUILD_FUZZERS)
  set_source_files_properties(src/io/stb_image_impl.cpp PROPERTIES COMPILE_OPTIONS
                              "-fno-sanitize=undefined")
endif()

find_package(assimp REQUIRED)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)

include(GNUInstallDirs)

# aer/version.hpp: the project version, and the git commit when built from a clone (configure
# time; "" otherwise), for `aer --version` and aer::versionText().
set(AER_GIT_COMMIT "")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                  OUTPUT_VARIABLE AER_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
configure_file(src/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/include/aer/version.hpp @ONLY)

# Text files as a generated C++ source at build time: std::string_view NAMESPACE::FUNCTION(name)
# gives a file's text by its base name (cmake/embed_text.cmake).
function(aer_embed_text output namespace function comment)
  string(REPLACE ";" "|" files_arg "${ARGN}")
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} -DFILES=${files_arg} -DNAMESPACE=${namespace}
            -DFUNCTION=${function} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "${comment}"
    VERBATIM)
endfunction()

# The web viewer (web/): its page, modules and meshoptimizer's decoder, embedded into aer_core for
# `aer export -o view.html` (src/io/web_viewer.cpp assembles them).
set(AER_WEB_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/web/vendor/meshopt_decoder.mjs
  ${CMAKE_CURRENT_SOURCE_DIR}/web/src/camera.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/src/weights.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/src/glb.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/src/render.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/src/app.js
)
set(AER_WEB_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/web_assets.cpp)
aer_embed_text(${AER_WEB_CPP} aer::web webAsset "Embedding the web viewer" ${AER_WEB_FILES})
# glTF export compression (EXT_meshopt_compression): Debian's libmeshoptimizer-dev.
find_package(meshoptimizer REQUIRED)
# The .aer's packed shading values (format 6): deflate, Debian's zlib1g-dev.
find_package(ZLIB REQUIRED)
# The .aer's checksum (format 7): XXH3, Debian's libxxhash-dev, used header-only.
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)

# Core library: every stage as pure functions over flat arrays; no OpenGL in here.
set(AER_CORE_SOURCES
  src/mesh/mesh.cpp
  src/mesh/appearance.cpp
  src/mesh/adjacency.cpp
  src/io/load.cpp
  src/io/read_common.cpp
  src/io/ply_read.cpp
  src/io/off_read.cpp
  src/io/obj_read.cpp
  src/io/assimp_read.cpp
  src/io/weld.cpp
  src/io/texture_read.cpp
  src/io/stb_image_impl.cpp
  src/io/gdal_api.cpp
  src/io/dem_read.cpp
  src/io/map_write.cpp
  src/io/ply_write.cpp
  src/io/file_util.cpp
  src/io/gltf_read.cpp
  src/io/gltf_write.cpp
  src/io/web_viewer.cpp
  ${AER_WEB_CPP}
  src/generate/generate.cpp
  src/hierarchy/hierarchy.cpp
  src/hierarchy/smooth_regions.cpp
  src/baselines/exaggerated.cpp
  src/baselines/radiance_scaling.cpp
  src/baselines/hillshade.cpp
  src/bake/lights.cpp
  src/bake/shading.cpp
  src/bake/adaptive.cpp
  src/bake/grid_bake.cpp
  src/bake/bake.cpp
  src/bake/aer_file.cpp
  src/bake/cast_shadows.cpp
  src/render/camera.cpp
  src/render/camera_json.cpp
  src/render/camera_controller.cpp
  src/render/weights.cpp
  src/render/image.cpp
  src/render/evaluate.cpp
  src/render/band_tags.cpp
)
add_library(aer_core STATIC ${AER_CORE_SOURCES})
target_include_directories(aer_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE src ${XXHASH_INCLUDE_DIR})
# Position-independent, so that the installed static libraries also link into shared objects
# (the Python module, a consumer's plugin).
set_target_properties(aer_core PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME core)
# The public headers use C++20 (std::span, designated initialisers): consumers get the standard
# with the target, whatever their own CMAKE_CXX_STANDARD.
target_compile_features(aer_core PUBLIC cxx_std_20)
# The kernel sums of the adaptive style's normal fields vectorise only when the compiler may
# evaluate both sides of a comparison without caring for floating-point traps (aer enables none):
# 3.4x faster there, and the results do not depend on it.
set_source_files_properties(src/bake/adaptive.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
# Optional cast shadows (SPEC §4, `aer bake --cast-shadows`) when Embree 3 is installed.
find_package(embree 3 QUIET)
if(embree_FOUND)
  target_compile_definitions(aer_core PRIVATE AER_HAVE_EMBREE)
  target_link_libraries(aer_core PRIVATE embree)
  message(STATUS "aer: cast shadows with Embree ${embree_VERSION}")
else()
  message(STATUS "aer: Embree 3 not found, building without cast shadows")
endif()
target_link_libraries(aer_core PUBLIC glm::glm PRIVATE assimp::assimp OpenMP::OpenMP_CXX
                      nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer ZLIB::ZLIB
                      ${CMAKE_DL_LIBS})
# DEM rasters (SPEC §10) through GDAL's C API: its headers at build time, libgdal itself opened at
# first use (src/io/gdal_api.hpp says why), so it is not linked.
find_path(GDAL_INCLUDE_DIR gdal.h PATH_SUFFIXES gdal)
if(NOT GDAL_INCLUDE_DIR)
  message(FATAL_ERROR "aer: GDAL's headers (gdal.h) not found: scripts/install-deps.sh installs libgdal-dev")
endif()
target_include_directories(aer_core PRIVATE ${GDAL_INCLUDE_DIR})
# The fuzz tree's core: aer_core's settings, without the sources that its two targets never link
# (the writers, the baselines, the evaluation: a third of its instrumented compile, some 45 s of
# CPU). A fuzzed source that comes to call one of these fails to link there, and the source then
# leaves this list.
if(AER_BUILD_FUZZERS)
  set(AER_FUZZ_CORE_SOURCES ${AER_CORE_SOURCES})
  list(REMOVE_ITEM AER_FUZZ_CORE_SOURCES
    src/mesh/appearance.cpp src/io/map_write.cpp src/io/ply_write.cpp src/io/gltf_write.cpp
    src/io/web_viewer.cpp ${AER_WEB_CPP} src/generate/generate.cpp src/baselines/exaggerated.cpp
    src/baselines/radiance_scaling.cpp src/baselines/hillshade.cpp src/render/camera_json.cpp
    src/render/camera_controller.cpp src/render/image.cpp src/render/evaluate.cpp
    src/render/band_tags.cpp)
  add_library(aer_fuzz_core STATIC ${AER_FUZZ_CORE_SOURCES})
  foreach(property INCLUDE_DIRECTORIES COMPILE_DEFINITIONS COMPILE_OPTIONS COMPILE_FEATURES
                   LINK_LIBRARIES INTERFACE_INCLUDE_DIRECTORIES INTERFACE_COMPILE_FEATURES
                   INTERFACE_LINK_LIBRARIES POSITION_INDEPENDENT_CODE)
    get_target_property(value aer_core ${property})
    if(value)
      set_target_properties(aer_fuzz_core PROPERTIES ${property} "${value}")
    endif()
  endforeach()
endif()

# The renderer (OpenGL 4.5 core through libepoxy; headless contexts through EGL). Shaders are the
# files under src/gl/shaders, embedded into a generated source at build time. libEGL is loaded by
# libepoxy at run time (its headers come with PkgConfig::EGL), so commands that draw nothing run on
# machines without it and createHeadlessContext() can say what to install.
set(AER_SHADERS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/mesh.vert.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/lambert.frag.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/hillshade.frag.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/aer.vert.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/aer.frag.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/face_id.frag.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/exaggerated.vert.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/exaggerated.frag.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/rs_buffers.frag.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/fullscreen.vert.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/radiance_scaling.frag.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/face_color.frag.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/albedo.vert.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/albedo.frag.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/surface_colour.vert.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/shaders/surface_colour.frag.glsl
)
set(AER_SHADERS_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/shaders.cpp)
aer_embed_text(${AER_SHADERS_CPP} aer::gl shaderSource "Embedding GLSL shaders" ${AER_SHADERS})
add_library(aer_gl STATIC
  src/gl/context_egl.cpp
  src/gl/gl_program.cpp
  src/gl/draw_triangles.cpp
  src/gl/renderer.cpp
  src/gl/albedo_pass.cpp
  src/gl/map.cpp
  src/gl/render_target.cpp
  src/gl/baseline_passes.cpp
  src/gl/prepare_method.cpp
  ${AER_SHADERS_CPP}
)
# The renderer's public headers (aer/render.hpp, aer/render_target.hpp) are its own include tree,
# gl/include: a consumer of aer::core alone sees no OpenGL.
target_include_directories(aer_gl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/gl/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE src/gl $<TARGET_PROPERTY:PkgConfig::EGL,INTERFACE_INCLUDE_DIRECTORIES>)
# epoxy is public: aer/render_target.hpp names GL types.
target_link_libraries(aer_gl PUBLIC aer_core PkgConfig::EPOXY PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(aer_gl PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME gl)
target_compile_features(aer_gl PUBLIC cxx_std_20)

add_executable(aer
  apps/aer/main.cpp
  apps/aer/cmd_gen.cpp
  apps/aer/cmd_info.cpp
  apps/aer/cmd_bake.cpp
  apps/aer/cmd_render.cpp
  apps/aer/cmd_map.cpp
  apps/aer/cmd_compare.cpp
  apps/aer/method_options.cpp
  apps/aer/cmd_debug_export.cpp
  apps/aer/cmd_export.cpp
  apps/aer/cmd_eval.cpp
  apps/aer/cmd_bench.cpp
  apps/aer/report.cpp
  apps/common/large_pages.cpp
)
target_link_libraries(aer PRIVATE aer_core aer_gl CLI11::CLI11 nlohmann_json::nlohmann_json
                      OpenMP::OpenMP_CXX)  # aer bench reports omp_get_max_threads()
# One unity source per batch of commands: CLI11 and nlohmann_json are header-only, and each file
# that uses them compiled their templates again (the 14 files took 68 s of a 2-core Release build,
# now 19 s). Each file keeps its helpers in a namespace of its own (bake_cmd, ...), so that no
# overload of one file's can be chosen by another's call. The library itself is not built this way:
# its floating-point code, and so the bytes it writes, must not depend on what a batch inlines.
set_target_properties(aer PROPERTIES UNITY_BUILD ON)

# The viewer (apps/aer-view): GLFW window, Dear ImGui panel. Debian ships ImGui's GLFW and OpenGL3
# backends as sources under /usr/share/doc (scripts/install-deps.sh restores them when stripped).
option(AER_BUILD_VIEWER "Build the aer-view viewer (GLFW, Dear ImGui)" ON)
if(AER_BUILD_VIEWER)
  find_package(glfw3 3.3 REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  set(AER_IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends CACHE PATH
      "Directory holding imgui_impl_glfw.cpp and imgui_impl_opengl3.cpp")
  find_path(AER_IMGUI_BACKEND_HEADERS imgui_impl_opengl3.h PATHS ${IMGUI_INCLUDE_DIRS} PATH_SUFFIXES backends REQUIRED)
  if(NOT EXISTS ${AER_IMGUI_BACKENDS}/imgui_impl_glfw.cpp OR NOT EXISTS ${AER_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
    message(FATAL_ERROR "aer-view: Dear ImGui backend sources not found in ${AER_IMGUI_BACKENDS}; "
                        "run scripts/install-deps.sh, set AER_IMGUI_BACKENDS, or -DAER_BUILD_VIEWER=OFF")
  endif()
  # The OpenGL3 backend goes through a wrapper that makes libepoxy its loader (see the wrapper).
  add_library(aer_imgui_backends STATIC ${AER_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
              apps/aer-view/imgui_impl_opengl3_epoxy.cpp)
  target_include_directories(aer_imgui_backends PUBLIC ${AER_IMGUI_BACKEND_HEADERS})
  target_compile_definitions(aer_imgui_backends PRIVATE
                             AER_IMGUI_OPENGL3_SOURCE="${AER_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp")
  target_compile_options(aer_imgui_backends PRIVATE -w)  # third-party code
  # Debian's imgui_impl_opengl3_loader.h fills its 53-entry pointer array with 54 procs (inside
  # the union, so harmless), which UBSan's bounds check reports on every viewer start (issue 10).
  if(AER_SANITIZE)
    target_compile_options(aer_imgui_backends PRIVATE -fno-sanitize=undefined)
  endif()
  target_link_libraries(aer_imgui_backends PUBLIC PkgConfig::IMGUI PkgConfig::EPOXY glfw ${CMAKE_DL_LIBS})
  add_executable(aer-view
    apps/aer-view/main.cpp
    apps/aer-view/viewer.cpp
    apps/aer-view/display_modes.cpp
    apps/common/large_pages.cpp
  )
  target_link_libraries(aer-view PRIVATE aer_core aer_gl aer_imgui_backends PkgConfig::EPOXY glfw CLI11::CLI11
                        Threads::Threads)
  install(TARGETS aer-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The Python module (python/): `import aer` from build/python, installed where the system's
# python3 finds it. On by default where pybind11 is found; not in sanitizer or fuzz builds (the
# interpreter does not carry their runtimes).
# The interpreter the module is for: Debian's python3 (its headers, its numpy), not whatever a
# version manager puts first on PATH. -DPYTHON_EXECUTABLE=... chooses another.
if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the aer module")
endif()
find_package(pybind11 CONFIG QUIET)
set(AER_PYTHON_DEFAULT OFF)
if(pybind11_FOUND AND NOT AER_SANITIZE AND NOT AER_BUILD_FUZZERS)
  set(AER_PYTHON_DEFAULT ON)
endif()
option(AER_PYTHON "Build the Python module (pybind11)" ${AER_PYTHON_DEFAULT})
if(AER_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "AER_PYTHON=ON needs pybind11 (Debian: pybind11-dev)")
  endif()
  pybind11_add_module(aer_python python/aer_module.cpp)
  target_link_libraries(aer_python PRIVATE aer_core aer_gl)
  set_target_properties(aer_python PROPERTIES OUTPUT_NAME aer
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python)
  # Debian's python3 looks in /usr/lib/python3/dist-packages and, for other prefixes, in
  # <prefix>/lib/python3.X/dist-packages.
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(AER_PYTHON_DIR_DEFAULT lib/python3/dist-packages)
  else()
    set(AER_PYTHON_DIR_DEFAULT lib/python${PYTHON_VERSION_MAJOR}.${PYTHON_VERSION_MINOR}/dist-packages)
  endif()
  set(AER_PYTHON_INSTALL_DIR ${AER_PYTHON_DIR_DEFAULT} CACHE STRING "Where cmake --install puts the module")
  install(TARGETS aer_python LIBRARY DESTINATION ${AER_PYTHON_INSTALL_DIR})
endif()

# The package: headers, the two libraries, a CMake config (find_package(aer) gives aer::core and
# aer::gl) and a pkg-config file (aer.pc). examples/ is built against it by `make test`.
install(DIRECTORY include/aer gl/include/aer ${CMAKE_CURRENT_BINARY_DIR}/generated/include/aer
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS aer_core aer_gl EXPORT aerTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS aer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
include(CMakePackageConfigHelpers)
set(AER_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/aer)
install(EXPORT aerTargets NAMESPACE aer:: DESTINATION ${AER_CMAKE_DIR})
set(AER_HAVE_EMBREE ${embree_FOUND})
configure_package_config_file(cmake/aerConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/aerConfig.cmake
                              INSTALL_DESTINATION ${AER_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/aerConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aerConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/aerConfigVersion.cmake
        DESTINATION ${AER_CMAKE_DIR})
if(embree_FOUND)
  set(AER_PC_EMBREE " -lembree3")
endif()
# Relocatable: the prefix is found from the .pc file's own place (cmake --install --prefix P).
file(RELATIVE_PATH AER_PC_UP /root/${CMAKE_INSTALL_LIBDIR}/pkgconfig /root)
configure_file(cmake/aer.pc.in ${CMAKE_CURRENT_BINARY_DIR}/aer.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aer.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(AER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AER_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(AER_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
