include(GoogleTest)
# Scenes the tests read live in assets/scenes; tests find them through this definition.
set(SALTATION_TEST_DEFS SALTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

file(GLOB CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(saltation_core_tests ${CORE_TESTS})
target_link_libraries(saltation_core_tests PRIVATE saltation_core GTest::gtest_main)
target_compile_definitions(saltation_core_tests PRIVATE ${SALTATION_TEST_DEFS})
gtest_discover_tests(saltation_core_tests TEST_PREFIX core. DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

file(GLOB APP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
if(APP_TESTS)
  add_executable(saltation_app_tests ${APP_TESTS})
  target_link_libraries(saltation_app_tests PRIVATE saltation_app GTest::gtest_main)
  target_compile_definitions(saltation_app_tests PRIVATE ${SALTATION_TEST_DEFS}
                             SALTATION_EXE="$<TARGET_FILE:saltation>")
  add_dependencies(saltation_app_tests saltation)
  gtest_discover_tests(saltation_app_tests TEST_PREFIX app. DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endif()

file(GLOB RENDER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp)
if(TARGET saltation_render AND RENDER_TESTS)
  add_executable(saltation_render_tests ${RENDER_TESTS})
  target_link_libraries(saltation_render_tests PRIVATE saltation_render saltation_core
                                                      GTest::gtest_main)
  target_compile_definitions(saltation_render_tests PRIVATE ${SALTATION_TEST_DEFS})
  gtest_discover_tests(saltation_render_tests TEST_PREFIX render. DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endif()
