# renderer: the .mi scene language, camera, sampler, Embree scene, shading and the tile loop.
file(GLOB REN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/mi/*.cpp)
add_library(fbtrace_renderer STATIC ${REN_SOURCES})
target_link_libraries(fbtrace_renderer PUBLIC fbtrace_base fbtrace_output
                      PRIVATE embree TBB::tbb tinyobjloader::tinyobjloader fbtrace_warnings)
