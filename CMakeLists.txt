cmake_minimum_required(VERSION 3.25)
project(speaku2 VERSION 0.1.0 DESCRIPTION "Audio-aligned lip-sync for blendshape rigs" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SPEAKU2_WERROR "Treat warnings as errors (on in CI)" OFF)
option(SPEAKU2_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SPEAKU2_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SPEAKU2_FUZZ "Build the libFuzzer harnesses of the parsers (clang; implies SPEAKU2_SANITIZE)" OFF)
if(SPEAKU2_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SPEAKU2_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(SPEAKU2_SANITIZE ON)
endif()

# Warnings: one INTERFACE target that every project target links.
add_library(speaku2_warnings INTERFACE)
target_compile_options(speaku2_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion
                       # Designated initializers that leave defaulted members out are intended.
                       -Wno-missing-field-initializers $<$<BOOL:${SPEAKU2_WERROR}>:-Werror>)
if(SPEAKU2_SANITIZE)
  # Every UBSan report stops the program (gcc and clang otherwise print it and go on), so a
  # report fails the test that caused it.
  # GCC's maybe-uninitialized analysis gives false positives under ASan's instrumentation (in
  # libstdc++'s <regex> here; GCC's manual warns of it), which -Werror would turn into errors.
  target_compile_options(speaku2_warnings INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer
                         $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  target_link_options(speaku2_warnings INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(SPEAKU2_FUZZ)
  # Coverage instrumentation for libFuzzer in every library; the harnesses add the driver.
  target_compile_options(speaku2_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()

# Every dependency is a Debian package (see scripts/setup.sh); nothing is downloaded here.
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Without the components Debian's kissfft config "succeeds" and defines no target.
find_package(kissfft CONFIG REQUIRED COMPONENTS SHARED float)
# libsndfile 1.2.0 on Debian ships only sndfile.pc.
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SOXR REQUIRED IMPORTED_TARGET soxr)
# The editor's local HTTP server (libcpp-httplib-dev); its tests use the same library's client.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# Debian's sphinxbase.pc names /usr/include/sphinxbase, which the package does not install, and
# CMake rejects imported targets with missing include paths: build the target by hand, keeping
# only the folders that exist.
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx sphinxbase)
add_library(speaku2_pocketsphinx INTERFACE)
foreach(dir IN LISTS POCKETSPHINX_INCLUDE_DIRS)
  if(IS_DIRECTORY "${dir}")
    target_include_directories(speaku2_pocketsphinx SYSTEM INTERFACE "${dir}")
  endif()
endforeach()
target_link_directories(speaku2_pocketsphinx INTERFACE ${POCKETSPHINX_LIBRARY_DIRS})
target_link_libraries(speaku2_pocketsphinx INTERFACE ${POCKETSPHINX_LIBRARIES})

include(cmake/EmbedData.cmake)

add_subdirectory(core)
add_subdirectory(audio)
add_subdirectory(align)
add_subdirectory(formats)
add_subdirectory(apps)
add_subdirectory(editor)  # the browser editor: speaku2 edit
add_subdirectory(bench)  # measurement programs (EXCLUDE_FROM_ALL)
if(SPEAKU2_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(SPEAKU2_BUILD_TESTS)
  enable_testing()
  find_package(GTest 1.12 REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
