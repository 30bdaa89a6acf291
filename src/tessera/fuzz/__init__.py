"""Atheris fuzz targets for the parsers of untrusted files."""
