"""MIRA shared leaf libraries: protocol, UDP codec, config, tracing, audio, voices, robot description, collision
checking, the safety projection and its IK limits, the service shell. Imports nothing of models, services or mira."""

import os as _os

# One BLAS/OpenMP thread per process unless the environment says otherwise: on this 2-core class of
# machine a second thread stalls whenever the other core is busy. Set here, before numpy or torch load.
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    _os.environ.setdefault(_name, "1")
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
# Offscreen rendering without a display (contact sheets, previews): MuJoCo reads this when it is imported.
if not _os.environ.get("DISPLAY"):
    _os.environ.setdefault("MUJOCO_GL", "osmesa")
