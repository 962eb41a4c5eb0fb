"""Per-family pipelines: ``print_parts(design)``, ``print_warnings(design)`` and
``write_sim(design, out, opts, progress, result)``."""
