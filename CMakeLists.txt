# avateer: one build of every module. See README.md for the two commands that drive it.
cmake_minimum_required(VERSION 3.25)
project(avateer VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# AVATEER_SANITIZE=ON is the second, clang build: ASan + UBSan on everything, libFuzzer targets,
# and only the tests that are not labelled gl (Mesa's allocations would drown LeakSanitizer).
option(AVATEER_SANITIZE "Build with ASan+UBSan (clang) and the libFuzzer targets" OFF)
option(AVATEER_BUILD_BENCH "Build bench/ (Google Benchmark)" ON)
# Where the real data lives: ../shared/data beside the repository, unless told otherwise.
set(AVATEER_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real data folder")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 false positive on std::string concatenation (GCC bug 105651).
  add_compile_options(-Wno-restrict)
endif()
if(AVATEER_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AVATEER_SANITIZE needs clang (configure with CXX=clang++ CC=clang)")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # libFuzzer's coverage instrumentation goes on the module libraries and the fuzz targets only
  # (avateer_module, avateer_fuzzer in cmake/avateer.cmake): tests and programs do not need it,
  # and it slows their compiling and running.
endif()

enable_testing()
# Other build folders whose tests `ctest` here runs too: scripts/test adds the sanitizer build, so
# one ctest run (and one summary) covers both.
set(AVATEER_EXTRA_TEST_DIRS "" CACHE STRING "Build folders whose CTest tests this build's ctest also runs")
if(AVATEER_EXTRA_TEST_DIRS)
  set(extra_tests_file ${CMAKE_BINARY_DIR}/avateer_extra_tests.cmake)
  file(WRITE ${extra_tests_file} "# Generated: include the tests of other build folders.\n")
  foreach(dir ${AVATEER_EXTRA_TEST_DIRS})
    file(APPEND ${extra_tests_file} "subdirs(\"${dir}\")\n")
  endforeach()
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${extra_tests_file})
endif()
include(GoogleTest)
include(cmake/avateer.cmake)

# Third-party libraries, all from Debian packages (scripts/debian-packages.txt). Each is included
# from one module's src/ only (see DESIGN.md).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(pugixml REQUIRED)
find_package(FlatBuffers REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio objdetect)
find_package(TinyGLTF REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(Ceres REQUIRED)
find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
# Debian's cnats CMake config names a libnats_static.a that the package does not ship; pkg-config
# describes the shared library correctly.
pkg_check_modules(NATS REQUIRED IMPORTED_TARGET libnats)
find_program(NATS_SERVER nats-server REQUIRED)
find_program(FLATC flatc REQUIRED)

# Modules, bottom to top (dependencies point down). apps/ holds the programs, above every module.
foreach(dir data-schema numerics gltf-io render blendshapes net tracker trainer annotator avatar-runtime room apps tests fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# The tree is formatted as .clang-format says (scripts/check-format; once, in the Release build).
if(NOT AVATEER_SANITIZE)
  add_test(NAME format COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-format)
  set_tests_properties(format PROPERTIES LABELS "unit")
endif()
if(AVATEER_BUILD_BENCH AND NOT AVATEER_SANITIZE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
