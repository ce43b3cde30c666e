# libFuzzer targets (docs/reliability.md "Fuzzing"), built by tools/fuzz in build-fuzz/ with
# clang: -DFBTRACE_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14. The libraries the targets reach are
# instrumented for coverage, AddressSanitizer and UBSan; libfbtrace_oiio.so is not: OpenImageIO's
# readers are not ours to fuzz, and the targets skip the formats it decodes.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FBTRACE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()
set(FB_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
foreach(lib fbtrace_base fbtrace_framebuffers fbtrace_output fbtrace_renderer)
    target_compile_options(${lib} PRIVATE ${FB_FUZZ_FLAGS})
endforeach()
# The module's static copies of the instrumented libraries call the sanitizer runtime, which
# only executables carry: its symbols stay undefined in the module (no target loads it).
get_target_property(fb_oiio_link fbtrace_oiio LINK_OPTIONS)
list(REMOVE_ITEM fb_oiio_link -Wl,--no-undefined)
set_target_properties(fbtrace_oiio PROPERTIES LINK_OPTIONS "${fb_oiio_link}")

# fbtrace_fuzz_target(NAME SOURCE LIBS...): build-fuzz/fuzz_NAME.
function(fbtrace_fuzz_target name source)
    add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${source})
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined
                           -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_${name} PRIVATE ${ARGN} fbtrace_warnings)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endfunction()

fbtrace_fuzz_target(mi mi_fuzz.cpp fbtrace_renderer)
fbtrace_fuzz_target(shader_params shader_params_fuzz.cpp fbtrace_renderer)
fbtrace_fuzz_target(obj obj_fuzz.cpp fbtrace_renderer)
fbtrace_fuzz_target(image image_fuzz.cpp fbtrace_output)
fbtrace_fuzz_target(mi_header mi_header_fuzz.cpp fbtrace_output)
fbtrace_fuzz_target(samples samples_fuzz.cpp fbtrace_framebuffers)
add_custom_target(fuzz_targets DEPENDS fuzz_mi fuzz_shader_params fuzz_obj fuzz_image
                  fuzz_mi_header fuzz_samples)
