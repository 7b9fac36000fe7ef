"""Settings for the whole Python test session, applied before any test module is imported."""
import os

# MuJoCo picks its OpenGL backend when it is first imported, by whichever test module comes first;
# the offscreen video test needs EGL (there is no display here), so every module gets it.
os.environ.setdefault("MUJOCO_GL", "egl")
