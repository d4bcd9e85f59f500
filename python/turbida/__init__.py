"""Turbida: a physically based spectral renderer for participating media.

The front door mirrors Mitsuba 3's::

    import turbida
    scene = turbida.load_dict({"type": "scene", ...})   # or turbida.load_file("scene.xml")
    img = turbida.render(scene, spp=64, seed=0)          # numpy float32 (H, W, 3), linear RGB
    turbida.write_image("out.exr", img)
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import FileError, OptionsError, Scene, SceneError, TurbidaError

__all__ = [
    "Scene",
    "TurbidaError",
    "SceneError",
    "FileError",
    "OptionsError",
    "load_dict",
    "load_file",
    "default_scene",
    "render",
    "write_image",
    "read_image",
    "__version__",
]

__version__ = _native.__version__

PathLike = Union[str, "os.PathLike[str]"]


def _jsonable(value: Any, arrays: Optional[list] = None, _ids: Optional[dict] = None) -> Any:
    """Turn numpy arrays and scalars (and tuples) into plain JSON values.

    With ``arrays`` (a list), a numpy array given as a ``gridvolume``'s ``"data"`` is not
    printed: it is appended to ``arrays`` as C-contiguous float32 and replaced by the
    placeholder ``{"array": k}`` (the same array object given twice is passed once)."""
    if _ids is None:
        _ids = {}
    if isinstance(value, Mapping):
        out = {}
        grid = value.get("type") == "gridvolume"
        for k, v in value.items():
            if grid and k == "data" and isinstance(v, np.ndarray) and arrays is not None:
                out["data"] = {"array": _grid_array(v, arrays, _ids)}
            else:
                out[str(k)] = _jsonable(v, arrays, _ids)
        return out
    if isinstance(value, (list, tuple)):
        return [_jsonable(v, arrays, _ids) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return value


def _grid_array(a: np.ndarray, arrays: list, ids: dict) -> int:
    """Index of ``a`` in ``arrays`` (appended as C-contiguous float32 on first sight)."""
    if id(a) in ids:
        return ids[id(a)]
    if a.dtype.kind not in "fiu":
        raise SceneError(
            f"gridvolume data: expected an array of real numbers (float32 or float64), "
            f"got dtype {a.dtype}"
        )
    arrays.append(np.ascontiguousarray(a, dtype=np.float32))
    ids[id(a)] = len(arrays) - 1
    return ids[id(a)]


def load_dict(scene: Mapping[str, Any], base_dir: Optional[PathLike] = None) -> Scene:
    """Build a scene from a dict with the same keys as the JSON scene format.

    ``base_dir`` resolves relative file names (meshes, images); default: the working directory.

    A ``gridvolume`` may take a numpy array as ``"data"`` instead of a ``"filename"``: shape
    ``(z, y, x)`` for one value per voxel or ``(z, y, x, 3)`` for RGB, indexed as numpy
    does, ``array[z, y, x]`` (x varies fastest, as in a ``.vol`` file). The array is handed to
    the renderer as float32 without going through JSON; ``Scene.to_json()`` then shows it as
    ``{"array": k}``.
    """
    if not isinstance(scene, Mapping):
        raise SceneError(f"load_dict expects a dict, got {type(scene).__name__}")
    arrays: list = []
    text = json.dumps(_jsonable(scene, arrays), allow_nan=True)
    return _native.load_json(
        text, os.fspath(base_dir) if base_dir is not None else None, arrays
    )


def load_file(path: PathLike, **defines: Any) -> Scene:
    """Load a native ``.json`` or Mitsuba 3 ``.xml`` scene; keyword arguments override the
    XML's ``<default>`` parameters (as Mitsuba's ``-D name=value``)."""
    pairs: Sequence[Tuple[str, str]] = [(k, str(v)) for k, v in defines.items()]
    return _native.load_file(os.fspath(path), list(pairs))


def default_scene() -> Scene:
    """The built-in default scene."""
    return _native.default_scene()


def render(
    scene: Scene, spp: Optional[int] = None, seed: Optional[int] = None, threads: Optional[int] = None
) -> np.ndarray:
    """Render to a float32 array of shape (height, width, 3) in linear Rec.709 RGB.

    The same ``seed`` gives the same image whatever ``threads`` is. The GIL is released."""
    return _native.render(scene, spp=spp, seed=seed, threads=threads)


def write_image(path: PathLike, array: np.ndarray, exposure: float = 0.0) -> None:
    """Write linear RGB (H, W, 3) to ``.exr`` (float), ``.png`` (sRGB 8-bit) or ``.pfm``."""
    a = np.ascontiguousarray(np.asarray(array, dtype=np.float32))
    if a.ndim != 3 or a.shape[2] != 3:
        raise OptionsError(f"write_image expects an array of shape (H, W, 3), got {a.shape}")
    _native.write_image(os.fspath(path), a, float(exposure))


def read_image(path: PathLike) -> np.ndarray:
    """Read an image file into float32 (H, W, 3) linear RGB."""
    return _native.read_image(os.fspath(path))
