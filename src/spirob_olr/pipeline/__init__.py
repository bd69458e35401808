"""The work of each DVC stage as plain functions (stages/ only read config and write files)."""
