# Types of the Rust extension (rust/src/python.rs); checked by mypy.stubtest in the tests.
import numpy as np
import numpy.typing as npt

__version__: str
STATUS_MESSAGES: list[str]
STATUS_SUCCESS: list[bool]

def geometric_median_batch(
    points: npt.NDArray[np.float64],
    weights: npt.NDArray[np.float64] | None,
    tol: float,
    max_iter: int,
    closed_form: bool,
    workers: int | None,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.bool_],
    npt.NDArray[np.uint8],
]: ...
def geometric_median_single(
    points: npt.NDArray[np.float64],
    weights: npt.NDArray[np.float64] | None,
    tol: float,
    max_iter: int,
    closed_form: bool,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float, float, int, int, bool, int]: ...
