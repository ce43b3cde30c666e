# framebuffers: data types, buffer kinds, plans, accumulation and resolve, conversions.
add_subdirectory(base)
file(GLOB FB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(fbtrace_framebuffers STATIC ${FB_SOURCES})
target_include_directories(fbtrace_framebuffers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fbtrace_framebuffers PUBLIC glm::glm fbtrace_base PRIVATE TBB::tbb fbtrace_warnings)
