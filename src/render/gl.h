// OpenGL 3.3 core declarations. libOSMesa exports the GL entry points itself, so the prototypes
// are linked directly; an EGL backend would link libOpenGL instead and keep this header.
#pragma once

#include "render/internal.h"

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
