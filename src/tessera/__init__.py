"""tessera: OpenGL 4.3 shader techniques on a sample scene, rendered and benchmarked."""

__version__ = "0.1.0"
