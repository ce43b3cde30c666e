# tools: the executables (the only code that may exit the process).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fbtrace.cpp)
    add_executable(fbtrace fbtrace.cpp)
    target_link_libraries(fbtrace PRIVATE fbtrace_renderer fbtrace_warnings)
    target_compile_definitions(fbtrace PRIVATE FBTRACE_VERSION="${PROJECT_VERSION}")
endif()
