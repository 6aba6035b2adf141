"""Type stubs of the Rust extension ``weldmap._weldmap`` (python/src/lib.rs). Use the package's
``weldmap.mesh`` and ``weldmap.sweep``, which fill every option and convert shapes and welds."""

from typing import Any, Optional, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

class Error(Exception):
    """Any weldmap failure; the message is the command line's one line."""

class InputError(Error):
    """A file that cannot be read (STEP, welds, limits) or holds nothing to mesh."""

class OptionsError(Error):
    """Options that cannot mesh anything."""

class WeldError(Error):
    """A weld that cannot be placed."""

class MeshError(Error):
    """A face that cannot be meshed, or a mesh over the node limit."""

WeldRow = tuple[str, float, float, float]

def mesh(
    files: Sequence[str],
    weld_file: Optional[str],
    welds: Optional[Sequence[WeldRow]],
    options: dict[str, Any],
) -> Mesh: ...
def sweep(
    file: str,
    point_file: Optional[str],
    points: Optional[Sequence[WeldRow]],
    options: dict[str, Any],
) -> HexMesh: ...

class Mesh:
    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def normals(self) -> npt.NDArray[np.float64]: ...
    @property
    def uv(self) -> npt.NDArray[np.float64]: ...
    @property
    def quads(self) -> npt.NDArray[np.int64]: ...
    @property
    def triangles(self) -> npt.NDArray[np.int64]: ...
    @property
    def weld_nodes(self) -> dict[str, int]: ...
    @property
    def quality(self) -> dict[str, npt.NDArray[np.float64]]: ...
    @property
    def quad_parts(self) -> npt.NDArray[np.int64]: ...
    @property
    def quad_faces(self) -> npt.NDArray[np.int64]: ...
    @property
    def part_names(self) -> list[str]: ...
    @property
    def report_json(self) -> str: ...
    @property
    def failed(self) -> list[str]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def connectors(self) -> npt.NDArray[np.int64]: ...
    def write(self, path: str) -> None: ...

class HexMesh:
    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def hexes(self) -> npt.NDArray[np.int64]: ...
    @property
    def skin_quads(self) -> npt.NDArray[np.int64]: ...
    @property
    def counts(self) -> list[int]: ...
    @property
    def load_nodes(self) -> dict[str, int]: ...
    @property
    def quality(self) -> dict[str, npt.NDArray[np.float64]]: ...
    @property
    def report_json(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...
    def write(self, path: str) -> None: ...
