"""Everything that talks to OpenGL: contexts, programs, textures, targets, timing, debug output."""

# The multisample counts a target may ask for (0: off), one list for the flags, the viewer's
# F8 cycle and the panel. A driver may use another count (llvmpipe makes every multisampled
# target 4x); what a target really got is `OffscreenTarget.samples`, read back from GL.
MSAA_LEVELS = (0, 2, 4, 8, 16)
