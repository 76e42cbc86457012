// Included by the renderer's internal headers (GL, the context, the passes, the queue): they
// build only inside saltation_render and its own tests, which CMake gives
// SALTATION_RENDER_INTERNAL. Everyone else draws through the public headers: renderer.h,
// frame_sink.h, canvas.h, png_io.h, movie_writer.h, colormap.h, view.h, ticks.h, frame_layout.h,
// geometry.h, contact_sheet.h.
#pragma once

#ifndef SALTATION_RENDER_INTERNAL
#error "an internal header of src/render: include its public headers (see internal.h)"
#endif
