"""The engine that simulates diagrams: flattening, the two backends, restarts at discontinuities, the one simulation entry point."""
