# The offscreen renderer: GL context, disk/trail/shape/text passes, colour maps, PNG and movie
# output, the frame sink and the figures' canvas (sources by glob: a new pass needs no line here).
# Its GL side is private: the internal headers (gl.h, gl_context.h, the passes; see internal.h)
# build only with SALTATION_RENDER_INTERNAL, which only this library and its tests get, so an app
# file that includes one fails to build. It uses only the
# header-only contracts of src/core (snapshot.h, sink.h, scene.h) and does not link
# saltation_core.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)   # reading PNG files
find_package(ZLIB REQUIRED)  # CRC-32 of the PNG chunks the writer makes
find_package(Freetype REQUIRED)

# Shaders, font and colour maps are compiled in: frames never depend on the working directory.
set(EMBED_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake)
set(EMBED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
function(saltation_embed header namespace)
  list(JOIN ARGN "|" files)
  add_custom_command(
    OUTPUT ${EMBED_DIR}/render/${header}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${EMBED_DIR}/render/${header} -DFILES=${files}
            -DNAMESPACE=${namespace} -P ${EMBED_SCRIPT}
    DEPENDS ${ARGN} ${EMBED_SCRIPT}
    COMMENT "Embedding ${header}"
    VERBATIM)
endfunction()

file(GLOB SHADER_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.vert
                                         ${PROJECT_SOURCE_DIR}/shaders/*.frag)
saltation_embed(embedded_shaders.h saltation::render::shaders ${SHADER_FILES})
saltation_embed(embedded_font.h saltation::render::fonts
                ${PROJECT_SOURCE_DIR}/assets/fonts/DejaVuSans.ttf)
saltation_embed(embedded_colormaps.h saltation::render::colormaps
                ${PROJECT_SOURCE_DIR}/assets/colormaps/viridis.csv
                ${PROJECT_SOURCE_DIR}/assets/colormaps/coolwarm.csv)

file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(saltation_render STATIC ${RENDER_SOURCES}
            ${EMBED_DIR}/render/embedded_shaders.h ${EMBED_DIR}/render/embedded_font.h
            ${EMBED_DIR}/render/embedded_colormaps.h)
target_include_directories(saltation_render PUBLIC ${PROJECT_SOURCE_DIR}/src
                                            PRIVATE ${EMBED_DIR})
target_link_libraries(saltation_render
  PUBLIC Threads::Threads saltation_core  # the scene types, and the movie formats a scene may name
  PRIVATE PkgConfig::OSMESA PNG::PNG ZLIB::ZLIB Freetype::Freetype nlohmann_json::nlohmann_json)
target_compile_definitions(saltation_render PRIVATE SALTATION_RENDER_INTERNAL=1)
saltation_warnings(saltation_render)
