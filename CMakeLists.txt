# fbtrace: mental ray's multi-buffer output system on a small Embree ray tracer.
cmake_minimum_required(VERSION 3.25)
project(fbtrace VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FBTRACE_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(FBTRACE_TESTS "Build the test suite" ON)
# Every target built with these sanitizers: "address,undefined" or "thread" (tools/setup test
# with FBTRACE_SANITIZE set uses a folder of its own; docs/reliability.md "Sanitizers").
set(FBTRACE_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread")
if(FBTRACE_SANITIZE)
    if(FBTRACE_SANITIZE MATCHES "thread" AND FBTRACE_SANITIZE MATCHES "address")
        message(FATAL_ERROR "FBTRACE_SANITIZE: ThreadSanitizer cannot run with AddressSanitizer")
    endif()
    add_compile_options(-fsanitize=${FBTRACE_SANITIZE} -fno-omit-frame-pointer)
    if(FBTRACE_SANITIZE MATCHES "undefined")
        # A report is a failure, not a line in a log nobody reads.
        add_compile_options(-fno-sanitize-recover=undefined)
    endif()
    # GCC 12's flow analysis misreads the sanitizers' instrumentation of std::function and
    # std::regex internals as reads of uninitialised members (-Wmaybe-uninitialized in
    # <bits/std_function.h>); the plain build keeps the warning.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
        add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wno-maybe-uninitialized>)
    endif()
    add_link_options(-fsanitize=${FBTRACE_SANITIZE})
    message(STATUS "fbtrace: every target built with -fsanitize=${FBTRACE_SANITIZE}")
endif()
# The libFuzzer targets of tests/fuzz, in a build folder of their own (tools/fuzz): clang only.
option(FBTRACE_FUZZ "Build the fuzz targets (tests/fuzz) instead of the test suite" OFF)
if(FBTRACE_FUZZ)
    set(FBTRACE_TESTS OFF)
endif()

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
# OpenImageIO 2.4: the library and its headers, found directly. Debian's CMake package for it
# also imports OpenImageIO's command-line tools (iconvert, iv, oiiotool...) and stops the
# configure when they are absent: they come with openimageio-tools (and Qt), which
# libopenimageio-dev does not pull in and fbtrace does not need to build.
find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h REQUIRED)
find_library(OIIO_LIBRARY OpenImageIO REQUIRED)
find_library(OIIO_UTIL_LIBRARY OpenImageIO_Util REQUIRED)
file(STRINGS "${OIIO_INCLUDE_DIR}/OpenImageIO/oiioversion.h" _oiio_version
     REGEX "^#define OIIO_VERSION_(MAJOR|MINOR) ")
string(REGEX REPLACE ".*MAJOR ([0-9]+).*MINOR ([0-9]+).*" "\\1.\\2" _oiio_version "${_oiio_version}")
if(_oiio_version VERSION_LESS 2.4)
    message(FATAL_ERROR "OpenImageIO ${_oiio_version} in ${OIIO_INCLUDE_DIR}: fbtrace needs 2.4")
endif()
message(STATUS "OpenImageIO ${_oiio_version}: ${OIIO_LIBRARY}")
add_library(OpenImageIO::OpenImageIO UNKNOWN IMPORTED)
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES
    IMPORTED_LOCATION "${OIIO_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OIIO_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${OIIO_UTIL_LIBRARY}")
find_package(glm REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Threads REQUIRED)
if(FBTRACE_TESTS)
    find_package(GTest REQUIRED)
endif()

# Executables land directly in the build folder: build/fbtrace, build/fbinfo, ...
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Nothing here reads errno after maths or traps on floating-point exceptions; saying so lets
# GCC inline sqrt and vectorise branch-free loops. Values are unchanged (no reassociation, no
# contraction: IEEE results, bit for bit).
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno> $<$<COMPILE_LANGUAGE:CXX>:-fno-trapping-math>)

add_library(fbtrace_warnings INTERFACE)
target_compile_options(fbtrace_warnings INTERFACE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
        -Woverloaded-virtual -Wcast-align -Wnull-dereference -Wimplicit-fallthrough>
    $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -Wpedantic>)
if(FBTRACE_WERROR)
    target_compile_options(fbtrace_warnings INTERFACE -Werror)
endif()

add_subdirectory(framebuffers)
add_subdirectory(output)
add_subdirectory(renderer)
add_subdirectory(tools)
if(FBTRACE_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(FBTRACE_FUZZ)
    add_subdirectory(tests/fuzz)
endif()
