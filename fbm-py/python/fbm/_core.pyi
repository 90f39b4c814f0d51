"""Type stubs of fbm's native module (re-exported by ``fbm``)."""

import os
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_Points = npt.NDArray[Union[np.float32, np.float64]]

__version__: str

class FbmError(Exception):
    """An error fbm reports: the file, what is wrong and what to do (the command's message)."""

class Recording:
    """A recording: labels, rate and points (frames × markers × 3, float32, mm, NaN = missing)."""

    def __init__(
        self,
        points: _Points,
        labels: Sequence[str],
        rate: float,
        *,
        convention_up: str = "+z",
        name: str = "recording",
    ) -> None:
        """A recording of ``points`` (frames × markers × 3, mm, NaN where missing)."""
    @property
    def points(self) -> npt.NDArray[np.float32]:
        """frames × markers × 3, float32, mm, NaN where a marker is missing."""
    @property
    def labels(self) -> list[str]:
        """Marker labels, one per column of ``points``."""
    @property
    def rate(self) -> float:
        """Frame rate in Hz."""
    @property
    def name(self) -> str:
        """The name a model gives as its source (the file name for ``read``)."""
    @property
    def units(self) -> str:
        """Units the file declared (points are always in mm)."""
    @property
    def first_frame(self) -> int:
        """The file's number of its first frame."""
    @property
    def warnings(self) -> list[str]:
        """What the reader found damaged but read past."""
    @property
    def dropped(self) -> list[tuple[str, str]]:
        """Channels that are not markers and were left out: (label, reason)."""
    @property
    def convention_up(self) -> str:
        """The up axis of the file format's convention (``+y`` TRC, ``+z`` C3D)."""
    def __len__(self) -> int: ...

class Model:
    """An inferred model: the fbm-model/1 document."""

    @staticmethod
    def from_json(text: str) -> "Model":
        """A model from its fbm-model/1 JSON text (as ``fbm infer -o`` writes it)."""
    @property
    def segments(self) -> list[list[str]]:
        """Each segment's marker labels (segment 0 is the top of the body)."""
    @property
    def parents(self) -> list[Optional[int]]:
        """Each segment's parent segment id (``None`` for the root)."""
    @property
    def root(self) -> Optional[int]:
        """The root segment's id."""
    @property
    def markers(self) -> list[str]:
        """Every marker label of the recording, in file order."""
    @property
    def warnings(self) -> list[str]:
        """The model's warnings."""
    @property
    def thresholds(self) -> tuple[float, float]:
        """T_R and T_C in mm."""
    def to_json(self) -> str:
        """The fbm-model/1 JSON, byte for byte what ``fbm infer -o`` writes."""
    def to_dict(self) -> dict[str, Any]:
        """The document as dicts and lists."""
    def tree(self) -> str:
        """The tree as text (what ``fbm infer`` prints)."""

def read(
    path: _Path,
    *,
    markers: Union[str, Sequence[str], None] = None,
    exclude: Union[str, Sequence[str], None] = None,
    frames: Optional[tuple[int, int]] = None,
    strict: bool = False,
    keep_spikes: bool = False,
    unlabelled: bool = False,
) -> Recording:
    """Reads a .c3d, .trc or .csv/.tsv recording as ``fbm infer`` does (glob patterns for
    markers/exclude, 1-based inclusive frames); ``unlabelled=True`` keeps a C3D file's
    unlabelled channels for ``label`` (no other option then)."""

def subject(recording: Recording, model: Optional[Model] = None) -> dict[str, Any]:
    """The ``fbm-subject/1`` document a labelled recording teaches (``fbm infer --subject``)."""

def label(
    recording: Recording,
    subject: dict[str, Any],
    *,
    scale: str = "same",
    check: bool = False,
) -> tuple[Recording, dict[str, Any]]:
    """Names the recording's trajectories with the subject's markers (``fbm label``): the
    labelled recording and the ``fbm-label/1`` report."""

def infer(
    points: Union[_Points, Recording],
    labels: Optional[Sequence[str]] = None,
    rate: Optional[float] = None,
    *,
    convention_up: str = "+z",
    name: str = "recording",
    **params: Any,
) -> Model:
    """Infers the model of ``points`` (frames × markers × 3, NaN = missing) or of a Recording.
    The GIL is released while it runs."""

def replay(
    points: Union[_Points, Recording],
    labels: Optional[Sequence[str]] = None,
    rate: Optional[float] = None,
    *,
    convention_up: str = "+z",
    name: str = "recording",
    **params: Any,
) -> Model:
    """Replays ``points`` or a Recording through the streaming engine frame by frame, as a
    device does: byte for byte the model ``fbm replay -o`` writes. The GIL is released."""

def infer_file(path: _Path, *more: _Path, **params: Any) -> Model:
    """Infers the model of a recording file; several files of one subject are pooled. The
    result is byte for byte ``fbm infer PATH... -o``."""

def skeleton(
    recording: Recording, model: Optional[Model] = None, *, method: str = "score"
) -> dict[str, Any]:
    """Joint centres (``"score"`` or ``"sphere"``): ``document`` (as ``fbm skeleton -o``),
    ``json``, ``labels`` (``J<child>``) and ``trajectories`` (frames × joints × 3, NaN = unknown)."""

def smooth(
    recording: Recording,
    model: Optional[Model] = None,
    *,
    cutoff_min: Optional[float] = None,
    cutoff_max: Optional[float] = None,
    causal: bool = False,
) -> tuple[Recording, dict[str, Any]]:
    """Low-passes each marker at a cut-off set by its rigidity (as ``fbm smooth``): the
    smoothed recording and the per-marker report."""

def fill(
    recording: Recording,
    model: Optional[Model] = None,
    *,
    method: str = "auto",
    max_gap: Optional[float] = None,
    repair: bool = True,
    artefact_k: float = 3.0,
) -> tuple[Recording, dict[str, Any]]:
    """Repairs the artefacts (unless ``repair`` is false: samples further than
    ``artefact_k`` × their normal distance from where their rigid partners carry them are
    removed, swapped labels exchanged back), then fills the gaps where it can (as ``fbm
    fill``): each marker carried by its most rigid partners and the model's joint centres,
    else Gløersen & Federolf's R2 (``method``: "auto", "rigid", "r2" or "linear"); gaps
    longer than ``max_gap`` seconds stay missing. The filled recording and the report of
    every artefact and gap."""

def default_params() -> dict[str, Any]:
    """The parameters ``infer`` takes, with their defaults (a model's ``params`` block)."""
