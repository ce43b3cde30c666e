# tools: the executables (the only code that may exit the process).
add_executable(fbtrace fbtrace.cpp)
target_link_libraries(fbtrace PRIVATE fbtrace_renderer fbtrace_warnings)
target_compile_definitions(fbtrace PRIVATE FBTRACE_VERSION="${PROJECT_VERSION}")

# fbtrace-mpi: the same program with the MPI tile exchange (docs/distributed.md), built when
# Open MPI's development files are there (tools/setup test installs them). Plain fbtrace
# starts it when an MPI launcher started fbtrace; nothing else links MPI.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
    add_executable(fbtrace-mpi fbtrace.cpp mpi_exchange.cpp)
    target_include_directories(fbtrace-mpi PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(fbtrace-mpi PRIVATE fbtrace_renderer TBB::tbb MPI::MPI_C
                                              fbtrace_warnings)
    # MPI's C interface only: no C++ bindings (libmpi_cxx) pulled in by <mpi.h>.
    target_compile_definitions(fbtrace-mpi PRIVATE FBTRACE_VERSION="${PROJECT_VERSION}"
                                                   FBTRACE_MPI=1 OMPI_SKIP_MPICXX=1
                                                   MPICH_SKIP_MPICXX=1)
    add_dependencies(fbtrace fbtrace-mpi)
    message(STATUS "fbtrace-mpi: MPI ${MPI_C_VERSION} (${MPI_C_LIBRARIES})")
else()
    message(STATUS "fbtrace-mpi: not built (no MPI; Debian: libopenmpi-dev)")
endif()

add_library(fbtrace_mesh_gen STATIC mesh_gen.cpp)
target_include_directories(fbtrace_mesh_gen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fbtrace_mesh_gen PRIVATE fbtrace_warnings)

add_executable(fbgen-mesh fbgen_mesh.cpp)
target_link_libraries(fbgen-mesh PRIVATE fbtrace_mesh_gen fbtrace_warnings)

add_executable(fbbench fbbench.cpp bench_load.cpp bench_write.cpp)
target_link_libraries(fbbench PRIVATE fbtrace_renderer fbtrace_mesh_gen fbtrace_warnings)
# fbbench's other modes and the scene they share, each in its own file.
target_sources(fbbench PRIVATE bench_scene.cpp bench_scaling.cpp bench_mpi.cpp)
target_link_libraries(fbbench PRIVATE TBB::tbb)
# fbbench --write puts OpenImageIO's own writers beside ours (the product loads it as a module).
target_link_libraries(fbbench PRIVATE OpenImageIO::OpenImageIO)

add_executable(fbspeed fbspeed.cpp)
target_link_libraries(fbspeed PRIVATE fbtrace_renderer fbtrace_mesh_gen fbtrace_warnings)

add_library(fbtrace_image_io STATIC image_io.cpp image_diff.cpp)
target_include_directories(fbtrace_image_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fbtrace_image_io PUBLIC fbtrace_output PRIVATE fbtrace_warnings)

add_executable(fbconvert fbconvert.cpp)
target_link_libraries(fbconvert PRIVATE fbtrace_image_io fbtrace_warnings)
add_executable(fbdiff fbdiff.cpp)
target_link_libraries(fbdiff PRIVATE fbtrace_image_io fbtrace_warnings)

# What fbinfo and fbsheet share: how each kind of data is named, measured and drawn.
add_library(fbtrace_tool_kit STATIC image_kind.cpp image_stats.cpp bitmap_font.cpp
            contact_sheet.cpp)
target_include_directories(fbtrace_tool_kit PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fbtrace_tool_kit PUBLIC fbtrace_image_io PRIVATE fbtrace_warnings)

add_executable(fbinfo fbinfo.cpp)
target_link_libraries(fbinfo PRIVATE fbtrace_tool_kit fbtrace_warnings)
add_executable(fbsheet fbsheet.cpp)
target_link_libraries(fbsheet PRIVATE fbtrace_tool_kit fbtrace_warnings)

# fbview: one self-contained HTML page of a render's files and samples. The page template is
# compiled in; zlib deflates the embedded arrays (the browser inflates them natively).
find_package(ZLIB REQUIRED)
add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fbview_template.cpp
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/fbview/page.html
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fbview_template.cpp
            -P ${CMAKE_CURRENT_SOURCE_DIR}/fbview/embed.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fbview/page.html
            ${CMAKE_CURRENT_SOURCE_DIR}/fbview/embed.cmake
    COMMENT "Embedding the fbview page template")
add_executable(fbview fbview.cpp view_page.cpp ${CMAKE_CURRENT_BINARY_DIR}/fbview_template.cpp)
target_link_libraries(fbview PRIVATE fbtrace_tool_kit ZLIB::ZLIB fbtrace_warnings)

# fbbench --startup: the start of a trivial C program, the baseline beside which it times the
# tools' start-up (tools/bench_startup.cpp).
target_sources(fbbench PRIVATE bench_startup.cpp)
add_executable(fbbench-true bench_true.c)
add_dependencies(fbbench fbbench-true)

include(GNUInstallDirs)
install(TARGETS fbtrace fbconvert fbdiff fbinfo fbsheet fbview RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
