"""The application: the ``nnfb`` command line, its commands (run, design's folder aside, tune,
reproduce, ls/show/summary/plot, view), run folders and sweeps."""
