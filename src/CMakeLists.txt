# The simulation core: no GL, no threads beyond the standard library.
file(GLOB SALTATION_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_library(saltation_core STATIC ${SALTATION_CORE_SOURCES})
target_include_directories(saltation_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saltation_core PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus
                                             nlohmann_json::nlohmann_json)
target_compile_definitions(saltation_core PUBLIC SALTATION_VERSION="${PROJECT_VERSION}"
                                                  SALTATION_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
# The commit the build compiles (core/provenance.cpp), looked up at every build.
set(SALTATION_GENERATED ${PROJECT_BINARY_DIR}/generated)
add_custom_target(saltation_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${SALTATION_GENERATED}/saltation_commit.h
          -P ${PROJECT_SOURCE_DIR}/scripts/commit.cmake
  BYPRODUCTS ${SALTATION_GENERATED}/saltation_commit.h
  VERBATIM)
add_dependencies(saltation_core saltation_commit)
target_include_directories(saltation_core PRIVATE ${SALTATION_GENERATED})
saltation_warnings(saltation_core)

if(SALTATION_RENDER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()

# The commands (sweeps, studies, live sessions, ...) in a library of their own, so the app tests
# can call them directly; main.cpp only parses the command line.
# One folder per part of the app (docs/ARCHITECTURE.md); cli/main.cpp is the executable's.
file(GLOB_RECURSE SALTATION_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
list(REMOVE_ITEM SALTATION_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/main.cpp)
add_library(saltation_app STATIC ${SALTATION_APP_SOURCES})
target_link_libraries(saltation_app PUBLIC saltation_core CLI11::CLI11 Threads::Threads)
if(TARGET saltation_render)
  target_link_libraries(saltation_app PUBLIC saltation_render)
  target_compile_definitions(saltation_app PUBLIC SALTATION_HAVE_RENDER=1)
endif()
saltation_warnings(saltation_app)
# `saltation serve`: Boost.Beast (header-only; Boost.System is header-only in 1.74) for HTTP and
# WebSocket, and its page compiled in by the renderer's embed script, so the binary serves it
# with no file and no network at run time.
target_link_libraries(saltation_app PUBLIC Boost::headers)
set(SERVE_PAGE_FILES ${PROJECT_SOURCE_DIR}/assets/serve/index.html
                     ${PROJECT_SOURCE_DIR}/assets/serve/app.js
                     ${PROJECT_SOURCE_DIR}/assets/serve/style.css)
set(SERVE_PAGE_HEADER ${SALTATION_GENERATED}/serve/embedded_page.h)
list(JOIN SERVE_PAGE_FILES "|" serve_page_list)
add_custom_command(
  OUTPUT ${SERVE_PAGE_HEADER}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${SERVE_PAGE_HEADER} -DFILES=${serve_page_list}
          -DNAMESPACE=saltation::serve::page -P ${CMAKE_CURRENT_SOURCE_DIR}/render/embed.cmake
  DEPENDS ${SERVE_PAGE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/render/embed.cmake
  COMMENT "Embedding the page of saltation serve"
  VERBATIM)
# The lessons the page can play (assets/lessons/), compiled in too.
set(SERVE_LESSON_FILES ${PROJECT_SOURCE_DIR}/assets/lessons/onset.txt
                       ${PROJECT_SOURCE_DIR}/assets/lessons/hysteresis.txt
                       ${PROJECT_SOURCE_DIR}/assets/lessons/effects.txt)
set(SERVE_LESSON_HEADER ${SALTATION_GENERATED}/serve/embedded_lessons.h)
list(JOIN SERVE_LESSON_FILES "|" serve_lesson_list)
add_custom_command(
  OUTPUT ${SERVE_LESSON_HEADER}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${SERVE_LESSON_HEADER} -DFILES=${serve_lesson_list}
          -DNAMESPACE=saltation::serve::lessons -P ${CMAKE_CURRENT_SOURCE_DIR}/render/embed.cmake
  DEPENDS ${SERVE_LESSON_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/render/embed.cmake
  COMMENT "Embedding the lessons of saltation serve"
  VERBATIM)
target_sources(saltation_app PRIVATE ${SERVE_PAGE_HEADER} ${SERVE_LESSON_HEADER})
target_include_directories(saltation_app PRIVATE ${SALTATION_GENERATED})

add_executable(saltation app/cli/main.cpp)
target_link_libraries(saltation PRIVATE saltation_app)
saltation_warnings(saltation)
set_target_properties(saltation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
