# output: output statements, plan building, the executor and the format registry.
file(GLOB OUT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/formats/*.cpp)

# Every OpenImageIO call lives in libfbtrace_oiio.so, loaded by the registry the first time an
# OIIO-backed format is written or read (formats/oiio_module.h): OpenImageIO pulls in ~260
# shared libraries, which every process paid at start-up when the executables linked it.
set(FB_OIIO_MODULE_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/formats/oiio_common.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/formats/oiio_formats.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/formats/exr.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/formats/oiio_module.cpp)
set(FB_OIIO_MODULE_SOURCES ${FB_OIIO_MODULE_SOURCES} PARENT_SCOPE)
list(REMOVE_ITEM OUT_SOURCES ${FB_OIIO_MODULE_SOURCES})

add_library(fbtrace_output STATIC ${OUT_SOURCES})
target_link_libraries(fbtrace_output PUBLIC fbtrace_base fbtrace_framebuffers ${CMAKE_DL_LIBS}
                      PRIVATE fbtrace_warnings)
# The executor writes independent statements in parallel; the run-length writers encode
# rows and tiles in parallel (output/formats/rle.h).
target_link_libraries(fbtrace_output PRIVATE TBB::tbb)
# The module's last place to look: test binaries run from build/tests.
target_compile_definitions(fbtrace_output PRIVATE FBTRACE_OIIO_BUILD_DIR="${CMAKE_BINARY_DIR}")
# Whatever links the registry can write every format: the module is built first.
add_dependencies(fbtrace_output fbtrace_oiio)

# The module: its own sources, its own copies of the byte sink and the naming code, and static
# copies of fbtrace_framebuffers and fbtrace_base, all hidden; only the entry point is exported
# (why copies: formats/oiio_module.cpp).
add_library(fbtrace_oiio MODULE ${FB_OIIO_MODULE_SOURCES}
            ${CMAKE_CURRENT_SOURCE_DIR}/byte_sink.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/formats/oiio_shared.cpp)
target_link_libraries(fbtrace_oiio PRIVATE fbtrace_framebuffers fbtrace_base
                      OpenImageIO::OpenImageIO fbtrace_warnings)
set_target_properties(fbtrace_oiio PROPERTIES
    OUTPUT_NAME fbtrace_oiio
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
target_link_options(fbtrace_oiio PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
include(GNUInstallDirs)
install(TARGETS fbtrace_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_BINDIR})
