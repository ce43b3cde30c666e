# Tests: one GoogleTest binary per module; ctest labels unit, format, e2e, faults.
include(GoogleTest)

# Image files written by other software, beside the repository and never copied into it
# (../shared/samples, or the environment's FBTRACE_SAMPLES_DIR at configure time); the tests
# that read them skip when the folder is absent.
set(fb_samples_default "${PROJECT_SOURCE_DIR}/../shared/samples")
if(DEFINED ENV{FBTRACE_SAMPLES_DIR})
    set(fb_samples_default "$ENV{FBTRACE_SAMPLES_DIR}")
endif()
set(FBTRACE_SAMPLES_DIR "${fb_samples_default}" CACHE PATH
    "Image files written by other software, read by the tests (they skip without them)")
if(NOT IS_DIRECTORY "${FBTRACE_SAMPLES_DIR}")
    if("$ENV{FBTRACE_REQUIRE_ALL}" STREQUAL "1")
        message(STATUS "fbtrace: no sample images at ${FBTRACE_SAMPLES_DIR}: their tests will fail (FBTRACE_REQUIRE_ALL=1)")
    else()
        message(STATUS "fbtrace: no sample images at ${FBTRACE_SAMPLES_DIR}: their tests will skip, each shown as Skipped")
    endif()
endif()

# fbtrace_test(NAME LIBS LABEL SOURCES...): one test binary, its tests discovered by ctest.
function(fbtrace_test name libs label)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE ${libs} GTest::gtest GTest::gtest_main fbtrace_warnings)
    target_compile_definitions(${name} PRIVATE
        FBTRACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        FBTRACE_BINARY_DIR="${PROJECT_BINARY_DIR}")
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
    gtest_discover_tests(${name} PROPERTIES LABELS ${label}
        WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB FB_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/framebuffers/*_test.cpp)
file(GLOB OUT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/output/*_test.cpp)
file(GLOB REN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/renderer/*_test.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/renderer/mi/*_test.cpp)
file(GLOB E2E_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*_test.cpp)
file(GLOB BROWSER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/browser/*_test.cpp)
file(GLOB HARD_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hard/*_test.cpp)

add_library(fbtrace_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
target_link_libraries(fbtrace_test_support PUBLIC fbtrace_output GTest::gtest PRIVATE fbtrace_warnings)
target_compile_definitions(fbtrace_test_support PUBLIC
    FBTRACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FBTRACE_BINARY_DIR="${PROJECT_BINARY_DIR}")

if(FB_TESTS)
    fbtrace_test(fbtrace_framebuffers_tests "fbtrace_framebuffers;fbtrace_test_support" unit ${FB_TESTS})
endif()
if(OUT_TESTS)
    fbtrace_test(fbtrace_output_tests "fbtrace_output;fbtrace_test_support" format ${OUT_TESTS})
    # Real files made by other software, beside the repository and never copied into it; the
    # tests that need them skip when the folder is absent.
    target_compile_definitions(fbtrace_output_tests PRIVATE
        FBTRACE_SAMPLES_DIR="${FBTRACE_SAMPLES_DIR}")
endif()
if(REN_TESTS)
    fbtrace_test(fbtrace_renderer_tests "fbtrace_renderer;fbtrace_test_support" unit ${REN_TESTS})
endif()
# Golden end-to-end tests (tests/golden/README.md): the comparer, its runner, and one ctest per
# scene. A scene is a .mi file under scenes/ or tests/e2e/scenes/ with a render statement (the
# same rule as golden::is_scene; golden.inventory checks that both agree).
add_library(fbtrace_golden STATIC ${CMAKE_CURRENT_SOURCE_DIR}/e2e/golden/golden.cpp)
target_link_libraries(fbtrace_golden PUBLIC fbtrace_image_io PRIVATE fbtrace_warnings)
add_executable(fbgolden ${CMAKE_CURRENT_SOURCE_DIR}/e2e/golden/fbgolden.cpp)
target_link_libraries(fbgolden PRIVATE fbtrace_golden fbtrace_warnings)
set_target_properties(fbgolden PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_dependencies(fbgolden fbtrace)

file(GLOB_RECURSE FB_GOLDEN_CANDIDATES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/*.mi)
file(GLOB FB_GOLDEN_E2E CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/e2e/scenes/*.mi)
list(APPEND FB_GOLDEN_CANDIDATES ${FB_GOLDEN_E2E})
set(FB_GOLDEN_IDS)
foreach(scene ${FB_GOLDEN_CANDIDATES})
    file(STRINGS ${scene} render_lines REGEX "^[ \t]*render[ \t]")
    if(NOT render_lines)
        continue()
    endif()
    file(RELATIVE_PATH id ${PROJECT_SOURCE_DIR} ${scene})
    string(REGEX REPLACE "^scenes/" "" id ${id})
    string(REGEX REPLACE "^tests/e2e/scenes/" "e2e/" id ${id})
    string(REGEX REPLACE "\\.mi$" "" id ${id})
    list(APPEND FB_GOLDEN_IDS ${id})
    add_test(NAME golden.${id}
             COMMAND fbgolden check --root ${PROJECT_SOURCE_DIR} --fbtrace $<TARGET_FILE:fbtrace>
                     --failures ${PROJECT_BINARY_DIR}/golden-failures ${id})
    set_tests_properties(golden.${id} PROPERTIES LABELS e2e TIMEOUT 120)
endforeach()
add_test(NAME golden.inventory
         COMMAND fbgolden inventory --root ${PROJECT_SOURCE_DIR} ${FB_GOLDEN_IDS})
set_tests_properties(golden.inventory PROPERTIES LABELS e2e)

if(E2E_TESTS)
    fbtrace_test(fbtrace_e2e_tests "fbtrace_renderer;fbtrace_golden;fbtrace_test_support" e2e
                 ${E2E_TESTS})
    add_dependencies(fbtrace_e2e_tests fbtrace fbconvert fbdiff fbinfo fbsheet fbbench)
    target_compile_definitions(fbtrace_e2e_tests PRIVATE
        FBTRACE_SAMPLES_DIR="${FBTRACE_SAMPLES_DIR}")
endif()
# The pixel inspector in headless Chromium (issue 17): label browser; each test skips, saying
# why, without chromium, unless FBTRACE_REQUIRE_ALL=1.
if(BROWSER_TESTS)
    fbtrace_test(fbtrace_browser_tests "fbtrace_renderer;fbtrace_golden;fbtrace_test_support"
                 browser ${BROWSER_TESTS})
    add_dependencies(fbtrace_browser_tests fbtrace fbview)
endif()
# Fault tests (docs/reliability.md, "Faults"): build/fbtrace killed, stopped and limited as a
# child process; label faults.
file(GLOB FAULT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/faults/*_test.cpp)
if(FAULT_TESTS)
    fbtrace_test(fbtrace_faults_tests "fbtrace_output;fbtrace_test_support" faults
                 ${FAULT_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/faults/fault_support.cpp)
    add_dependencies(fbtrace_faults_tests fbtrace)
endif()
# Distributed rendering (docs/distributed.md): mpirun -np 1..4 against one process; label mpi.
# Built with or without MPI: without mpirun or build/fbtrace-mpi its tests skip, saying which
# (FBTRACE_REQUIRE_ALL=1: fail).
file(GLOB MPI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/*_test.cpp)
if(MPI_TESTS)
    fbtrace_test(fbtrace_mpi_tests "fbtrace_golden;fbtrace_test_support" mpi ${MPI_TESTS})
    add_dependencies(fbtrace_mpi_tests fbtrace)
endif()
if(HARD_TESTS)
    fbtrace_test(fbtrace_hard_tests "fbtrace_renderer;fbtrace_test_support" hard ${HARD_TESTS})
endif()

# Output shader libraries written in plain C (output/shaders/examples), each its own .so as a
# user would build it: the example, the same built for a wrong ABI version, and a library
# without the entry point.
function(fbtrace_c_shader target output source)
    add_library(${target} MODULE ${source})
    set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${output}
        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/shaders C_STANDARD 99
        C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/output)
    target_link_libraries(${target} PRIVATE fbtrace_warnings)
    foreach(t ${ARGN})
        target_compile_definitions(${target} PRIVATE ${t})
    endforeach()
endfunction()
set(FB_EXAMPLES ${PROJECT_SOURCE_DIR}/output/shaders/examples)
fbtrace_c_shader(fbtrace_example_depth_tint depth_tint ${FB_EXAMPLES}/depth_tint.c)
fbtrace_c_shader(fbtrace_example_depth_tint_abi99 depth_tint_abi99 ${FB_EXAMPLES}/depth_tint.c
                 EXAMPLE_ABI_VERSION=99)
fbtrace_c_shader(fbtrace_example_not_a_shader not_a_shader ${FB_EXAMPLES}/not_a_shader.c)
if(E2E_TESTS)
    add_dependencies(fbtrace_e2e_tests fbtrace_example_depth_tint fbtrace_example_depth_tint_abi99
                     fbtrace_example_not_a_shader)
endif()

# The hand-written readers on malformed files under AddressSanitizer and UBSan (in every build
# but a ThreadSanitizer one, which cannot link ASan): an
# out-of-bounds read or undefined operation aborts the test. The registry and every format
# source are compiled in, sanitized (the test walks the registry for its subjects); the rest of
# the frame-buffer library comes unsanitized.
if(NOT FBTRACE_SANITIZE MATCHES "thread")
file(GLOB FB_ASAN_FORMAT_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/output/formats/*.cpp)
# The OpenImageIO-backed formats stay in libfbtrace_oiio.so, loaded from the build folder.
list(REMOVE_ITEM FB_ASAN_FORMAT_SOURCES ${FB_OIIO_MODULE_SOURCES})
set(FB_ASAN_SOURCES
    ${PROJECT_SOURCE_DIR}/output/byte_sink.cpp
    ${FB_ASAN_FORMAT_SOURCES}
    ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/output/legacy_malformed_test.cpp)
add_executable(fbtrace_formats_asan_tests ${FB_ASAN_SOURCES})
target_include_directories(fbtrace_formats_asan_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fbtrace_formats_asan_tests PRIVATE
    FBTRACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FBTRACE_BINARY_DIR="${PROJECT_BINARY_DIR}"
    FBTRACE_OIIO_BUILD_DIR="${PROJECT_BINARY_DIR}")
target_compile_options(fbtrace_formats_asan_tests PRIVATE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g)
target_link_options(fbtrace_formats_asan_tests PRIVATE -fsanitize=address,undefined)
target_link_libraries(fbtrace_formats_asan_tests PRIVATE GTest::gtest GTest::gtest_main
                      fbtrace_framebuffers fbtrace_base ${CMAKE_DL_LIBS} fbtrace_warnings)
add_dependencies(fbtrace_formats_asan_tests fbtrace_oiio)
# The run-length writers encode rows in parallel (output/formats/rle.h).
target_link_libraries(fbtrace_formats_asan_tests PRIVATE TBB::tbb)
set_target_properties(fbtrace_formats_asan_tests PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(fbtrace_formats_asan_tests TEST_PREFIX "asan." PROPERTIES LABELS format
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests DISCOVERY_TIMEOUT 60)
endif()

# The libFuzzer targets (tests/fuzz, docs/reliability.md "Fuzzing"), label fuzz: tools/fuzz
# builds them in build-fuzz/ with clang 14, runs each for 10 seconds from the seeds and
# replays every committed regression input, which must not crash. Without clang 14 and
# libclang-rt-14-dev the tests skip, saying why (tools/fuzz exits 77), or fail with
# FBTRACE_REQUIRE_ALL=1. One at a time: each run takes a core, and they share build-fuzz/.
set(FB_FUZZ_TOOL ${PROJECT_SOURCE_DIR}/tools/fuzz)
set(FB_FUZZ_ENV "FBTRACE_SHARED_DIR=${FBTRACE_SAMPLES_DIR}/..")
add_test(NAME fuzz.build COMMAND ${FB_FUZZ_TOOL} --build)
set_tests_properties(fuzz.build PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_targets
                     SKIP_RETURN_CODE 77 TIMEOUT 1800 RESOURCE_LOCK fuzz)
foreach(target mi shader_params obj image mi_header samples)
    add_test(NAME fuzz.${target} COMMAND ${FB_FUZZ_TOOL} --no-build ${target} 10)
    set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_targets
                         SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK fuzz
                         ENVIRONMENT "${FB_FUZZ_ENV}")
    file(GLOB fb_regressions CONFIGURE_DEPENDS
         ${PROJECT_SOURCE_DIR}/tests/fuzz/regressions/${target}/*)
    if(fb_regressions)
        add_test(NAME fuzz.regressions.${target}
                 COMMAND ${FB_FUZZ_TOOL} --no-build --replay ${target} ${fb_regressions})
        set_tests_properties(fuzz.regressions.${target} PROPERTIES LABELS fuzz
                             FIXTURES_REQUIRED fuzz_targets SKIP_RETURN_CODE 77 TIMEOUT 300)
    endif()
endforeach()

# docs/speed-vs-error.md's figures match a fresh run: fbspeed re-renders a few settings and
# compares their (deterministic) error figures with the committed CSV; times are not compared.
add_test(NAME speed_vs_error.FiguresMatchAFreshRun
         COMMAND fbspeed --check ${PROJECT_SOURCE_DIR}/docs/speed-vs-error.csv
                 --dir ${PROJECT_BINARY_DIR}/tests/fbspeed-check)
set_tests_properties(speed_vs_error.FiguresMatchAFreshRun PROPERTIES LABELS e2e
                     ENVIRONMENT FBTRACE_EMBREE_CONFIG=isa=avx2)

# tools/peer-bench is a benchmark (blender, minutes), not a test: these only check that it
# parses its options and skips with exit 0, saying why, when blender is not there.
add_test(NAME peer_bench.Help COMMAND ${PROJECT_SOURCE_DIR}/tools/peer-bench --help)
add_test(NAME peer_bench.SkipsWithoutBlender
         COMMAND ${PROJECT_SOURCE_DIR}/tools/peer-bench --blender /nonexistent/blender)
set_tests_properties(peer_bench.Help PROPERTIES LABELS e2e PASS_REGULAR_EXPRESSION "--quick")
set_tests_properties(peer_bench.SkipsWithoutBlender PROPERTIES LABELS e2e
                     PASS_REGULAR_EXPRESSION "skipped: no `/nonexistent/blender`")
