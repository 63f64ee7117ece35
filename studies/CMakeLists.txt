# dem2d-study: the study programs of studies/*.cpp behind one command line (study_main.cpp).
find_package(Threads REQUIRED)
file(GLOB DEM2D_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dem2d-study ${DEM2D_STUDY_SOURCES})
target_include_directories(dem2d-study PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem2d-study PRIVATE dem2d_app dem2d_plots Threads::Threads)
target_compile_definitions(dem2d-study PRIVATE DEM2D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
