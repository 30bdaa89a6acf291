"""Asset loaders: textures, images, models and scene files; untrusted input becomes TesseraError."""
