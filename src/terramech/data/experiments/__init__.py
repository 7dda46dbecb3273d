"""Measured wheel tests bundled with terramech (see README.md and NOTICE here)."""
