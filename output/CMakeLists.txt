# output: output statements, plan building, the executor and the format registry.
file(GLOB OUT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/formats/*.cpp)
add_library(fbtrace_output STATIC ${OUT_SOURCES})
target_link_libraries(fbtrace_output PUBLIC fbtrace_base fbtrace_framebuffers
                      PRIVATE OpenImageIO::OpenImageIO ${CMAKE_DL_LIBS} fbtrace_warnings)
# The run-length writers encode rows and tiles in parallel (output/formats/rle.h).
target_link_libraries(fbtrace_output PRIVATE TBB::tbb)
