"""dashcad: parametric CAD, print files and simulation models for compliant manipulators.

Data flows one way:

    YAML -> validated, frozen params (mm, deg) -> parts (manifold3d solids, part frame)
         -> assembly (links, joints, tendons, sites) -> exporters (STL/3MF, URDF, MJCF, manifest)

Library code never prints; the click CLI in :mod:`dashcad.cli` is a thin layer over
:func:`dashcad.build.build` and friends.
"""

__version__ = "0.1.0"

from dashcad.geometry.kernel import serial as _serial_kernel  # noqa: E402

_serial_kernel()  # before any other geometry: one thread, the same bytes (see kernel.py)
