"""The programs of the package, one module each with main(): the console scripts of
pyproject.toml (drl-plot, drl-seeds, drl-sweep, ...), also `python -m decrl.tools.NAME`."""
