# base: what every layer uses and none owns: Diagnostics (file:line:col messages, SourceLoc)
# and overflow-checked size arithmetic. Namespace fbtrace, std only; framebuffers, output and
# renderer each link it directly. It sits in this folder only because the project's top-level
# folders are fixed; it depends on nothing of framebuffers.
add_library(fbtrace_base STATIC ${CMAKE_CURRENT_SOURCE_DIR}/diagnostics.cpp)
target_include_directories(fbtrace_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fbtrace_base PRIVATE fbtrace_warnings)
