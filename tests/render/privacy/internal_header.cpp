// Must not build: app code cannot reach the renderer's GL (tests/CMakeLists.txt).
#include "render/gl.h"

int privacy_check() {
  return GL_COLOR_BUFFER_BIT;
}
