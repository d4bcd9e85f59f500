"""Grid volumes from three sources (issue #3): a Mitsuba ``.vol`` file, a headerless float32
file with ``resolution``, and a numpy array as ``"data"``. The same grid must render
bit-identically from all three, numpy's axis order ``array[z, y, x]`` must put a voxel where
the ``.vol`` layout puts it, and malformed arrays must raise ``SceneError``. Small and fast."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

import turbida

# (z, y, x): every axis different, so that a swapped axis changes the image.
SHAPE = (3, 4, 5)
SPP = 4
SEED = 3


def write_vol(path: Path, array: np.ndarray) -> None:
    """A Mitsuba ``.vol`` file (version 3, float32) over the unit cube, from an array in numpy
    order (z, y, x) or (z, y, x, c)."""
    a = np.asarray(array, dtype="<f4")
    channels = a.shape[3] if a.ndim == 4 else 1
    zres, yres, xres = a.shape[:3]
    header = b"VOL" + bytes([3]) + struct.pack("<5i", 1, xres, yres, zres, channels)
    header += struct.pack("<6f", 0, 0, 0, 1, 1, 1)
    assert len(header) == 48
    path.write_bytes(header + np.ascontiguousarray(a).tobytes())


def write_raw(path: Path, array: np.ndarray) -> None:
    """Headerless little-endian float32, C order: x fastest."""
    path.write_bytes(np.ascontiguousarray(array, dtype="<f4").tobytes())


def grid() -> np.ndarray:
    """Thin everywhere, one dense voxel at array index [2, 1, 3]."""
    a = np.full(SHAPE, 0.3, dtype=np.float32)
    a[2, 1, 3] = 3.0
    a[0, 3, 0] = 1.5
    return a


def scene(sigma_t: dict, albedo=0.8, width=16, height=12, extra=None) -> dict:
    """A cube [-0.5, 0.5]^3 of heterogeneous medium whose sigma_t is the gridvolume with
    keys ``sigma_t``, under a constant sky."""
    g = {"type": "gridvolume", "filter_type": "nearest",
         "to_world": [{"translate": [-0.5, -0.5, -0.5]}]}
    g.update(sigma_t)
    s = {
        "type": "scene",
        "integrator": {"type": "volpath", "max_depth": 8},
        "sensor": {"type": "perspective", "fov": 35,
                   "to_world": [{"lookat": {"origin": [0, 0, 3], "target": [0, 0, 0],
                                            "up": [0, 1, 0]}}],
                   "film": {"type": "hdrfilm", "width": width, "height": height}},
        "smoke": {"type": "heterogeneous", "scale": 3, "albedo": albedo, "sigma_t": g},
        "box": {"type": "cube", "bsdf": {"type": "null"}, "to_world": [{"scale": 0.5}],
                "interior": {"type": "ref", "id": "smoke"}},
        "sky": {"type": "constant", "radiance": 1},
    }
    s.update(extra or {})
    return s


def render(s: dict, base_dir=None) -> np.ndarray:
    return turbida.render(turbida.load_dict(s, base_dir=base_dir), spp=SPP, seed=SEED)


def test_vol_raw_and_numpy_render_identically(tmp_path):
    a = grid()
    write_vol(tmp_path / "g.vol", a)
    write_raw(tmp_path / "g.raw", a)
    z, y, x = SHAPE
    from_vol = render(scene({"filename": "g.vol"}), tmp_path)
    from_raw = render(scene({"filename": "g.raw", "resolution": [x, y, z]}), tmp_path)
    from_array = render(scene({"data": a}))
    assert from_vol.std() > 0.01, "the medium should be visible"
    np.testing.assert_array_equal(from_raw, from_vol)
    np.testing.assert_array_equal(from_array, from_vol)
    # float64, a non-contiguous view and nested lists are the same grid.
    np.testing.assert_array_equal(render(scene({"data": a.astype(np.float64)})), from_vol)
    view = np.ascontiguousarray(a[:, :, ::-1])[:, :, ::-1]
    assert not view.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(render(scene({"data": view})), from_vol)
    np.testing.assert_array_equal(render(scene({"data": a.tolist()})), from_vol)
    # An explicit resolution [x, y, z] that matches the array is accepted.
    np.testing.assert_array_equal(
        render(scene({"data": a, "resolution": [x, y, z], "channels": 1})), from_vol
    )


def test_rgb_albedo_array_matches_vol(tmp_path):
    rng = np.random.default_rng(1)
    albedo = rng.uniform(0.1, 0.9, SHAPE + (3,)).astype(np.float32)
    write_vol(tmp_path / "a.vol", albedo)
    a = grid()
    place = {"type": "gridvolume", "filter_type": "nearest",
             "to_world": [{"translate": [-0.5, -0.5, -0.5]}]}
    from_vol = render(scene({"data": a}, albedo=dict(place, filename="a.vol")), tmp_path)
    from_array = render(scene({"data": a}, albedo=dict(place, data=albedo)))
    np.testing.assert_array_equal(from_array, from_vol)


def test_axis_order_matters():
    a = grid()
    base = render(scene({"data": a}))
    # The same values with x and z swapped: another medium, another image.
    swapped = np.ascontiguousarray(a.transpose(2, 1, 0))
    assert not np.array_equal(render(scene({"data": swapped})), base)
    # With the resolution stated, the swap is caught.
    z, y, x = SHAPE
    with pytest.raises(turbida.SceneError, match=r"array\[z, y, x\]"):
        turbida.load_dict(scene({"data": swapped, "resolution": [x, y, z]}))


def darkness_centroid(img: np.ndarray) -> np.ndarray:
    """(row, column) of the centre of the pixels darker than half the sky (about 1)."""
    rows, cols = np.nonzero(img.mean(axis=2) < 0.5)
    assert rows.size > 0, "nothing dark in the image"
    return np.array([rows.mean(), cols.mean()])


def test_voxel_at_array_index_lands_at_its_world_position():
    """A lone opaque voxel at array[z, y, x] covers the world box of voxel (x, y, z): it
    shows where a small black sphere at that voxel's centre shows."""
    nz, ny, nx = SHAPE
    z, y, x = 2, 3, 4  # high x, high y, high z: top right, nearest the camera
    a = np.zeros(SHAPE, dtype=np.float32)
    a[z, y, x] = 100.0
    centre = [(x + 0.5) / nx - 0.5, (y + 0.5) / ny - 0.5, (z + 0.5) / nz - 0.5]
    size = dict(width=48, height=48)
    voxel = render(scene({"data": a}, albedo=0.0, **size))
    sphere = scene({"data": np.zeros(SHAPE, dtype=np.float32)}, albedo=0.0, **size,
                   extra={"ball": {"type": "sphere", "center": centre, "radius": 0.09,
                                   "bsdf": {"type": "diffuse", "reflectance": 0}}})
    ball = render(sphere)
    got, want = darkness_centroid(voxel), darkness_centroid(ball)
    assert np.abs(got - want).max() < 1.5, f"voxel seen at {got}, its centre at {want}"
    # And it is not where the mirrored index would put it.
    mirrored = np.zeros(SHAPE, dtype=np.float32)
    mirrored[z, ny - 1 - y, nx - 1 - x] = 100.0
    other = darkness_centroid(render(scene({"data": mirrored}, albedo=0.0, **size)))
    assert np.abs(other - want).max() > 10


@pytest.mark.parametrize(
    "array, message",
    [
        (np.ones((4, 4), np.float32), r"shape \(z, y, x\) or \(z, y, x, 3\), got shape \(4, 4\)"),
        (np.ones((2, 3, 4, 2), np.float32), r"\(2, 3, 4, 2\).*expected 1 or 3"),
        (np.ones((2, 3, 4, 3, 1), np.float32), r"got shape \(2, 3, 4, 3, 1\) \(5-D\)"),
        (np.ones((2, 0, 4), np.float32), r"at least 1 long"),
    ],
)
def test_bad_shapes_raise_scene_error(array, message):
    with pytest.raises(turbida.SceneError, match=message) as e:
        turbida.load_dict(scene({"data": array}))
    assert "smoke" in str(e.value) and "sigma_t.data" in str(e.value)


def test_bad_values_and_dtypes_raise_scene_error(tmp_path):
    a = grid()
    a[1, 2, 4] = np.nan
    where = r"voxel \(x 4, y 2, z 1\) \(array index \[1, 2, 4\]\) is NaN"
    with pytest.raises(turbida.SceneError, match=where):
        turbida.load_dict(scene({"data": a}))
    with pytest.raises(turbida.SceneError, match="dtype complex"):
        turbida.load_dict(scene({"data": grid().astype(np.complex64)}))
    with pytest.raises(turbida.SceneError, match="not both"):
        turbida.load_dict(scene({"data": grid(), "filename": "g.vol"}))
    with pytest.raises(turbida.SceneError, match="use_grid_bbox"):
        turbida.load_dict(scene({"data": grid(), "use_grid_bbox": True}))
    # A raw file of the wrong size names the file and both sizes.
    write_raw(tmp_path / "g.raw", grid())
    with pytest.raises(turbida.SceneError, match=r"g\.raw.*needs 480 bytes, the file has 240"):
        turbida.load_dict(scene({"filename": "g.raw", "resolution": [5, 4, 6]}), base_dir=tmp_path)
    with pytest.raises(turbida.SceneError, match=r"not a \.vol file.*resolution"):
        turbida.load_dict(scene({"filename": "g.raw"}), base_dir=tmp_path)


def test_array_is_not_printed_into_the_json():
    s = turbida.load_dict(scene({"data": grid()}))
    text = s.to_json()
    assert '"array": 0' in text and len(text) < 4000
