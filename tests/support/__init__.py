"""Helpers the tests share (no tests here): import them as `from support.NAME import ...`."""
