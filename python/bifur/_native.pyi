"""Type stubs of the extension module `bifur._native` (python/src/lib.rs). The public
API is `bifur` itself (`bifur/__init__.py`, annotated); these are its building blocks."""

from typing import List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

class CriticalError(RuntimeError):
    """A numerical failure of the analysis."""

    kind: str
    """"branch", "start", "budget", "no_hopf", "numerical", "uncertified", ..."""

def parameters_json() -> str: ...
def critical_json(
    params: Sequence[Tuple[str, float]],
    v_range: Optional[Tuple[float, float]] = None,
    gradient: bool = False,
) -> str: ...
def critical_many(
    samples: npt.NDArray[np.float64],
    names: Sequence[str],
    params: Sequence[Tuple[str, float]],
    v_range: Optional[Tuple[float, float]] = None,
    threads: Optional[int] = None,
    warm: bool = True,
    progress: bool = False,
) -> Tuple[npt.NDArray[np.float64], List[str], List[Optional[str]], List[Optional[str]]]: ...
def diagram_json(
    params: Sequence[Tuple[str, float]],
    v_min: float,
    v_max: float,
    v_range: Optional[Tuple[float, float]] = None,
) -> str: ...
def uq_json(
    params: Sequence[Tuple[str, float]],
    method: str,
    order: int,
    uncertain: Sequence[str],
    samples: Optional[int] = None,
    seed: int = 1,
    scrambles: int = 8,
    tolerance: Optional[float] = None,
    max_nodes: Optional[int] = None,
    relative_std: Optional[float] = None,
    preset: str = "independent-sides",
    inputs_toml: Optional[str] = None,
    warm: bool = True,
    allow_failures: bool = False,
) -> str: ...
