"""Bundled data: soil presets and built-in scenarios, each with its source."""
