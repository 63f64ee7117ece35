file(GLOB DEM2D_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(dem2d_tests ${DEM2D_TEST_SOURCES})
target_link_libraries(dem2d_tests PRIVATE dem2d_app GTest::gtest GTest::gtest_main)
if(TARGET dem2d_plots)
  target_link_libraries(dem2d_tests PRIVATE dem2d_plots)
endif()
target_compile_definitions(dem2d_tests PRIVATE
  DEM2D_BINARY_DIR="${CMAKE_BINARY_DIR}" DEM2D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
include(GoogleTest)
# ctest runs two tests at once on two cores: OpenMP threads that spin at barriers (libgomp's default)
# would lose their time slices to the other test (src/app/threads.hpp), so the tests wait passively.
gtest_discover_tests(dem2d_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=passive")
