"""Everything that talks to OpenGL: contexts, programs, textures, targets, timing, debug output."""
