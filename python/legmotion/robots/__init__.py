"""Geometry for fitting robot configs to a URDF (``legmotion robot fit``, ``legmotion robot check``).

- :mod:`legmotion.robots.urdf_geometry`: the URDF's link tree and each link's meshes (trimesh);
- :mod:`legmotion.robots.sole_fit`: a sole frame and polygon from the lowest flat face of a foot;
- :mod:`legmotion.robots.sphere_fit`: a few spheres covering a link, and their measured quality.

These modules need the ``[robots]`` extra (trimesh).
"""
