"""fbm: which motion-capture markers ride on the same body part and how the parts connect,
inferred from raw marker trajectories with no template (the Functional Body Mesh).

    >>> import fbm
    >>> rec = fbm.read("walk.c3d")              # labels, rate, points (frames × markers × 3, NaN = missing)
    >>> model = fbm.infer(rec)                  # or fbm.infer(points, labels, rate)
    >>> print(model.tree())
    >>> model.to_json()                         # the fbm-model/1 document `fbm infer -o` writes
    >>> filled, report = fbm.fill(rec)          # gaps filled from the rigid partners and joints
    >>> who = fbm.subject(rec)                  # what labelling needs of this (labelled) subject
    >>> named, report = fbm.label(fbm.read("next.c3d", unlabelled=True), who)

Parameters of `infer` and `infer_file` are the model's ``params`` block by name
(``fbm.default_params()``), e.g. ``mode="streaming"``, ``up="+z"``, ``split_ratio=0``, and
``method="kirk"`` for a whole method. Errors are ``fbm.FbmError`` with the command's message,
``TypeError``/``ValueError`` for arguments of the wrong kind.
"""

from ._core import (
    FbmError,
    Model,
    Recording,
    __version__,
    default_params,
    fill,
    infer,
    infer_file,
    label,
    read,
    replay,
    skeleton,
    smooth,
    subject,
)

__all__ = [
    "FbmError",
    "Model",
    "Recording",
    "__version__",
    "default_params",
    "fill",
    "infer",
    "infer_file",
    "label",
    "read",
    "replay",
    "skeleton",
    "smooth",
    "subject",
]
