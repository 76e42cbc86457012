include(GoogleTest)

# ctest labels: unit (no simulation: parsing, fits, colour maps, estimators), physics (simulates
# and checks against values derived by hand), cli (runs the program), render (draws frames), and
# slow (tens of seconds or more on a loaded 2-core machine, whatever their group).
# `ctest -LE slow` is the quick check; `ctest -L unit` runs in seconds.
set(SALTATION_SLOW "WholeRun.*:ReducedStudy.*:Sweep.TwoShards*:Sweep.ReducedPlan*:Sweep.KilledSweep*:HardCase.LargeBed*:Live.ScriptedSessionTheFlux*:View.DefaultMovie*")
# Discovers the target's tests three times over: its unit suites, the slow ones, and the rest
# under `label` (ctest writes one label per discovery here: a list would be split).
function(saltation_discover target prefix label unit_suites)
  gtest_discover_tests(${target} TEST_PREFIX ${prefix} DISCOVERY_TIMEOUT 60
                       TEST_FILTER "${unit_suites}" PROPERTIES TIMEOUT 900 LABELS unit)
  gtest_discover_tests(${target} TEST_PREFIX ${prefix} DISCOVERY_TIMEOUT 60
                       TEST_FILTER "-${unit_suites}:${SALTATION_SLOW}"
                       PROPERTIES TIMEOUT 900 LABELS ${label})
  gtest_discover_tests(${target} TEST_PREFIX ${prefix} DISCOVERY_TIMEOUT 60
                       TEST_FILTER "${SALTATION_SLOW}" PROPERTIES TIMEOUT 900 LABELS slow)
endfunction()
# Scenes the tests read live in assets/scenes; tests find them through this definition.
set(SALTATION_TEST_DEFS SALTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

file(GLOB CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(saltation_core_tests ${CORE_TESTS})
target_link_libraries(saltation_core_tests PRIVATE saltation_core GTest::gtest_main)
target_compile_definitions(saltation_core_tests PRIVATE ${SALTATION_TEST_DEFS})
saltation_discover(saltation_core_tests core. physics
                   "Scene.*:SceneError.*:ScenePreset.*:Model.*:Provenance.*:AtomicFile.*:Errors.*:Text.*:StateIo.*")

file(GLOB_RECURSE APP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
if(APP_TESTS)
  add_executable(saltation_app_tests ${APP_TESTS})
  target_link_libraries(saltation_app_tests PRIVATE saltation_app GTest::gtest_main)
  # The CLI tests' shared harness: #include "app/cli_harness.h".
  target_include_directories(saltation_app_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(saltation_app_tests PRIVATE ${SALTATION_TEST_DEFS}
                             SALTATION_EXE="$<TARGET_FILE:saltation>")
  add_dependencies(saltation_app_tests saltation)
  saltation_discover(saltation_app_tests app. cli
                     "Lifetime.*:Survival.*:PoolLive.*:LifetimeLaw.*:OnsetEstimator.*:Fit.*:TrajectoryFile.*:Script.*:Results.*:WorkPool.*:SweepPlan.*:RunList.*:RunFolder.*:ComparePanels.*:SweepLocks.*:SweepProgress.*:FigureCommon.*:Control.*:ServerToken.*:RateMeter.*")
endif()

file(GLOB RENDER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp)
if(TARGET saltation_render AND RENDER_TESTS)
  find_package(ZLIB REQUIRED)  # test_png_io inflates the written streams itself
  add_executable(saltation_render_tests ${RENDER_TESTS})
  target_link_libraries(saltation_render_tests PRIVATE saltation_render saltation_core
                                                      ZLIB::ZLIB GTest::gtest_main)
  # The renderer's tests look at its internals (passes, layer cache, GL context).
  target_compile_definitions(saltation_render_tests PRIVATE ${SALTATION_TEST_DEFS}
                             SALTATION_RENDER_INTERNAL=1)
  saltation_discover(saltation_render_tests render. render
                     "Colormap.*:ColorScale.*:Png.*:ContactSheet.*:Ticks.*:ShapeBatch.*")

  # The internals are private: a file outside the renderer that includes one does not build (the
  # first check, which must fail with internal.h's message), while a public header does.
  foreach(check internal public)
    add_library(render_privacy_${check} OBJECT EXCLUDE_FROM_ALL
                ${CMAKE_CURRENT_SOURCE_DIR}/render/privacy/${check}_header.cpp)
    target_link_libraries(render_privacy_${check} PRIVATE saltation_render)
    add_test(NAME render.Privacy.${check}Header
             COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target render_privacy_${check})
  endforeach()
  set_tests_properties(render.Privacy.internalHeader PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "an internal header of src/render")
  set_tests_properties(render.Privacy.publicHeader PROPERTIES LABELS unit)
endif()
