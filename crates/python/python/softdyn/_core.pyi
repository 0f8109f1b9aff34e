"""Type stubs of softdyn's Rust core (``softdyn._core``); the package ``softdyn`` re-exports
every name. Units: lengths in d, stresses in P, times in t_St = 3 pi eta / P."""

from __future__ import annotations

import os
import pathlib
from typing import Any, Literal, Optional, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike[str]]
Value = Union[bool, int, float, str, list[Any], dict[str, Any]]
FloatArray = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike

class Scene:
    """A simulation scene: every parameter of a run, validated.

    Every key has a default, the paper's Table II. Keys are read as attributes (``scene.h0``,
    a whole table: ``scene.protocol``) or by path (``scene["material.h0"]``), and set by
    ``scene.replace(h0=2e-3, n=500)``, which returns a new, validated scene. A bad key or
    value raises :class:`softdyn.SceneError` naming it.
    """

    def __init__(self, **keys: Value) -> None:
        """The default scene with the keys given set: ``Scene(h0=2e-3, n=500)``."""
    @staticmethod
    def default() -> Scene:
        """The paper's Table II (``softdyn scene --default``), N = 1000."""
    @staticmethod
    def demo() -> Scene:
        """The demo scene of ``softdyn run``: N = 150, h0 = 5e-2, tau = 0.5, ``fast``."""
    @staticmethod
    def from_toml(path: PathLike) -> Scene:
        """Reads and validates a scene file; errors name file, line, column and key."""
    @staticmethod
    def from_toml_str(text: str, name: str = "<string>") -> Scene:
        """Parses and validates scene text (``name`` in the errors)."""
    def to_toml(self, path: Optional[PathLike] = None) -> str:
        """The scene as TOML (every key, exact); written to ``path`` when given."""
    def replace(self, **keys: Value) -> Scene:
        """A new scene with the keys set (bare names or ``**{"material.h0": ...}``),
        validated; the CLI's rules for presets and protocol kinds apply."""
    def keys(self) -> list[str]:
        """Every key as a dotted path, table by table."""
    def to_dict(self) -> dict[str, Any]:
        """The scene as nested dicts, one per table."""
    def warnings(self) -> list[str]:
        """The scene's non-fatal remarks (and those on its loose box)."""
    @property
    def dt(self) -> float:
        """Time step ``dt_over_tm t_M``, in t_St."""
    def __getitem__(self, key: str) -> Any:
        """A key by name or dotted path; a table as a dict; ``None`` for an unset key."""
    def __getattr__(self, name: str) -> Any:
        """A key or table by name: ``scene.h0``, ``scene.protocol``."""
    def __eq__(self, other: object) -> bool: ...

class Cell:
    """The Lees-Edwards periodic cell of a state (lengths in d)."""

    lx: float
    height: float
    lz: float
    offset: float
    strain: float
    gamma_dot: float
    height_rate: float
    @property
    def sides(self) -> tuple[float, float, float]:
        """``(lx, height, lz)``."""
    @property
    def volume(self) -> float: ...

class Packing:
    """A simulation state: a packing from :func:`prepare`, or a run's checkpoint or final
    state (:func:`load` reads any). Arrays are copies."""

    @property
    def positions(self) -> FloatArray:
        """Centres, ``(N, 3)``, in d."""
    @property
    def velocities(self) -> FloatArray:
        """Velocities, ``(N, 3)``, in d / t_St."""
    @property
    def spins(self) -> FloatArray:
        """Angular velocities, ``(N, 3)``, in 1 / t_St."""
    @property
    def radii(self) -> FloatArray:
        """Radii, ``(N,)``, in d."""
    @property
    def pairs(self) -> dict[str, npt.NDArray[Any]]:
        """The pairs within the cut-off: ``i``, ``j``, ``gap``, ``delta_t``, ``theta``,
        ``branch``, ``gap_rate``."""
    @property
    def cell(self) -> Cell: ...
    @property
    def summary(self) -> dict[str, Any]:
        """Packing fraction, cell, pairs, load-bearing pairs, coordination, mean gap / h0,
        residual stresses, kinetic energy (what ``softdyn prepare`` prints)."""
    @property
    def preparation(self) -> Optional[dict[str, Any]]:
        """How a preparation of this session went (times, steps, wall time)."""
    @property
    def scene(self) -> Scene: ...
    @property
    def kind(self) -> Literal["packing", "checkpoint", "final"]: ...
    @property
    def n(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def step(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def softdyn_version(self) -> str: ...
    @property
    def path(self) -> Optional[pathlib.Path]:
        """The file it was read from or last saved to."""
    def save(self, path: PathLike) -> None:
        """Writes the state file (exact, atomic), as ``softdyn prepare --out``."""
    def tile(self, copies: int) -> Packing:
        """The ``copies x copies x copies`` periodic replica (``softdyn tile``), in memory."""

class Run:
    """A shear run's folder: ``series.csv``, ``run.json``, states, analysis."""

    def __init__(self, path: PathLike) -> None: ...
    @property
    def path(self) -> pathlib.Path: ...
    def __fspath__(self) -> str: ...
    @property
    def series(self) -> dict[str, FloatArray]:
        """``series.csv``, one array per column, in file order."""
    def to_pandas(self) -> Any:
        """``series.csv`` as a pandas DataFrame (needs pandas)."""
    @property
    def record(self) -> dict[str, Any]:
        """``run.json``."""
    @property
    def stop_reason(self) -> Optional[str]: ...
    @property
    def finished(self) -> bool: ...
    @property
    def scene(self) -> Scene: ...
    @property
    def final_state(self) -> Optional[Packing]:
        """``final.json``, once the run has finished."""
    @property
    def checkpoint(self) -> Optional[Packing]:
        """``checkpoint.json``, the last checkpoint."""
    def analyze(
        self,
        *,
        h_sep: float = 1.0,
        skip_ramp: Optional[float] = None,
        max_strain: Optional[float] = None,
        beta: Optional[float] = None,
        transient_strain: float = 1.0,
        write: bool = True,
        plot: bool = False,
    ) -> dict[str, Any]:
        """:func:`softdyn.analyze` of this run."""

def prepare(
    scene: Scene, out: Optional[PathLike] = None, *, progress: Optional[bool] = None
) -> Packing:
    """A dense static packing under P (``softdyn prepare``), written to ``out`` when given.
    Ctrl-C: ``KeyboardInterrupt``, nothing written."""

def load(path: PathLike) -> Packing:
    """Reads a state file (packing, checkpoint or final state)."""

def shear(
    packing: Union[Packing, PathLike],
    out: PathLike,
    *,
    tau: Optional[float] = None,
    t_max: Optional[float] = None,
    vtk_every: Optional[float] = None,
    progress: Optional[bool] = None,
    massless: bool = False,
    **protocol: Value,
) -> Run:
    """Shears the packing into the run folder ``out`` (``softdyn shear``), under its scene
    with the numerics and protocol keys given set; ``massless=True`` shears it with massless
    particles (``--massless``: ``material.ti = 0``, with ``preset="overdamped"`` or
    ``preset="adaptive"``). Ctrl-C: a checkpoint, then ``KeyboardInterrupt``; :func:`resume`
    continues."""

def resume(out: Union[Run, PathLike], *, progress: Optional[bool] = None) -> Run:
    """Continues a killed or interrupted run from its last checkpoint (``softdyn shear
    --resume``), to the same bytes as an uninterrupted run."""

def analyze(
    run: Union[Run, PathLike],
    *,
    h_sep: float = 1.0,
    skip_ramp: Optional[float] = None,
    max_strain: Optional[float] = None,
    beta: Optional[float] = None,
    transient_strain: float = 1.0,
    write: bool = True,
    plot: bool = False,
) -> dict[str, Any]:
    """The reading of a run (``softdyn analyze``), what ``analysis.json`` holds: the creep
    time Delta and its readings for the creep test; the steady state (after
    ``transient_strain``), the moduli or the flow curve of the other protocols. Written unless
    ``write=False``; ``gamma.png`` with ``plot`` (creep)."""

@overload
def t_sep(h0: float, kappa: float = 1e-3, h_sep: float = 1.0) -> float:
    """The separation time of Eq. (5), t_St (arrays broadcast together)."""
@overload
def t_sep(h0: ArrayLike, kappa: ArrayLike = 1e-3, h_sep: ArrayLike = 1.0) -> FloatArray: ...
def t_sep_regime(h0: float, kappa: float = 1e-3) -> Literal["poiseuille", "hertz"]:
    """The regime of Eq. (5) at h0."""

def hertz_crossover(kappa: float = 1e-3) -> float:
    """``kappa^(2/3)``, in d."""

def pair_law(
    h: ArrayLike,
    delta_n: ArrayLike,
    *,
    kappa: float = 1e-3,
    h0: float = 2e-3,
    alpha: float = 8.0,
    d_ij: Optional[ArrayLike] = None,
) -> dict[str, Any]:
    """The normal pair law at gaps h and deflections delta_n: ``force``, ``f_dir``,
    ``gap_rate``, ``zeta``, ``lambda``, ``a``, ``k``, ``f_conf`` (arrays, or floats for
    scalar inputs)."""

def timescales(
    *,
    preset: Optional[Literal["grains", "bubbles"]] = None,
    diameter: Optional[float] = None,
    viscosity: Optional[float] = None,
    young: Optional[float] = None,
    stress: Optional[float] = None,
    density: Optional[float] = None,
) -> dict[str, Any]:
    """The time scales of Eqs. (1)-(4) from SI inputs (``softdyn timescales``)."""

