"""The application: scene files, the pyvista viewer and renderer, plots and the ``kinetoscope`` CLI."""

__version__ = "0.1.0"
