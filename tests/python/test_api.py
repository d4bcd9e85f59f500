"""The Python API: load_dict / render / write_image / read_image and the error classes."""

from __future__ import annotations

import math

import numpy as np
import pytest

import turbida

WIDTH, HEIGHT = 16, 12  # deliberately not square, to catch a transposed (W, H) image
SPP = 4
SEED = 3
OTHER_SEED = 4
PNG_TOL = 0.005  # linear-space error of an 8-bit sRGB round trip (half a step at white: 0.5/255 * 2.27)


def small_scene(**overrides) -> dict:
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 4},
        "sensor": {
            "type": "perspective",
            "fov": 40,
            "to_world": [{"lookat": {"origin": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0]}}],
            "film": {"type": "hdrfilm", "width": WIDTH, "height": HEIGHT, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": SPP, "seed": 0},
        },
        "sky": {"type": "constant", "radiance": [0.4, 0.5, 0.6]},
        "ball": {"type": "sphere", "center": [0, 0, 0], "radius": 1.0,
                 "bsdf": {"type": "diffuse", "reflectance": [0.7, 0.3, 0.2]}},
    }
    d.update(overrides)
    return d


@pytest.fixture(scope="module")
def scene():
    return turbida.load_dict(small_scene())


def test_render_shape_dtype_finite(scene):
    img = turbida.render(scene, spp=SPP, seed=SEED)
    assert isinstance(img, np.ndarray)
    assert img.shape == (HEIGHT, WIDTH, 3)
    assert img.dtype == np.float32
    assert np.all(np.isfinite(img))
    assert img.min() >= 0.0
    # The sky is visible in the corners, the sphere in the middle: not a blank image.
    assert img.mean() > 0.05
    assert not np.allclose(img[0, 0], img[HEIGHT // 2, WIDTH // 2])


def test_same_seed_same_image_any_thread_count(scene):
    a = turbida.render(scene, spp=SPP, seed=SEED, threads=1)
    b = turbida.render(scene, spp=SPP, seed=SEED, threads=2)
    c = turbida.render(scene, spp=SPP, seed=SEED, threads=1)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)


def test_different_seed_different_image(scene):
    a = turbida.render(scene, spp=SPP, seed=SEED)
    b = turbida.render(scene, spp=SPP, seed=OTHER_SEED)
    assert not np.array_equal(a, b)


def test_spp_argument_overrides_sampler(scene):
    # Same seed, different spp: a different estimate (the scene's sample_count is overridden).
    a = turbida.render(scene, spp=1, seed=SEED)
    b = turbida.render(scene, spp=SPP, seed=SEED)
    assert not np.array_equal(a, b)


def _test_image() -> np.ndarray:
    y, x = np.mgrid[0:HEIGHT, 0:WIDTH].astype(np.float32)
    img = np.stack([x / (WIDTH - 1), y / (HEIGHT - 1), 0.5 * (x + y) / (WIDTH + HEIGHT - 2)], axis=-1)
    return img.astype(np.float32)


@pytest.mark.parametrize("ext", ["exr", "pfm"])
def test_float_image_round_trip_is_exact(tmp_path, ext):
    img = _test_image() * 7.5  # HDR values survive
    img[0, 0] = [1e-6, 123.25, 0.0]
    p = tmp_path / f"img.{ext}"
    turbida.write_image(p, img)
    back = turbida.read_image(p)
    assert back.shape == img.shape and back.dtype == np.float32
    np.testing.assert_array_equal(back, img)


def test_png_round_trip(tmp_path):
    img = _test_image()
    p = tmp_path / "img.png"
    turbida.write_image(p, img)
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    back = turbida.read_image(p)
    assert back.shape == img.shape
    np.testing.assert_allclose(back, img, atol=PNG_TOL)


def test_write_image_rejects_wrong_shape(tmp_path):
    with pytest.raises(turbida.OptionsError):
        turbida.write_image(tmp_path / "x.exr", np.zeros((4, 4), np.float32))


def test_error_hierarchy():
    for cls in (turbida.SceneError, turbida.FileError, turbida.OptionsError):
        assert issubclass(cls, turbida.TurbidaError)
    assert issubclass(turbida.TurbidaError, Exception)


def test_unknown_key_suggests_the_closest():
    d = small_scene()
    d["ball"]["bsdf"] = {"type": "diffuse", "reflectanse": 0.5}
    with pytest.raises(turbida.SceneError) as e:
        turbida.load_dict(d)
    msg = str(e.value)
    assert "did you mean" in msg and "reflectance" in msg, msg


def test_unknown_plugin_type_suggests_the_closest():
    d = small_scene()
    d["ball"]["bsdf"] = {"type": "difuse"}
    with pytest.raises(turbida.SceneError) as e:
        turbida.load_dict(d)
    assert "did you mean" in str(e.value) and "diffuse" in str(e.value), str(e.value)


def test_missing_mesh_file_names_the_file(tmp_path):
    d = small_scene(mesh={"type": "obj", "filename": "no_such_mesh_123.obj"})
    with pytest.raises((turbida.FileError, turbida.SceneError)) as e:
        turbida.load_dict(d, base_dir=tmp_path)
    assert "no_such_mesh_123.obj" in str(e.value), str(e.value)


def test_missing_scene_file_names_the_file(tmp_path):
    p = tmp_path / "no_such_scene_456.xml"
    with pytest.raises((turbida.FileError, turbida.SceneError)) as e:
        turbida.load_file(p)
    assert "no_such_scene_456.xml" in str(e.value), str(e.value)


def test_negative_reflectance_is_rejected():
    d = small_scene()
    d["ball"]["bsdf"] = {"type": "diffuse", "reflectance": [0.5, -0.2, 0.5]}
    with pytest.raises(turbida.SceneError):
        turbida.load_dict(d)


def test_nan_value_is_rejected():
    d = small_scene()
    d["ball"]["radius"] = math.nan
    with pytest.raises(turbida.SceneError):
        turbida.load_dict(d)


def test_zero_spp_is_an_options_error(scene):
    with pytest.raises(turbida.OptionsError):
        turbida.render(scene, spp=0)


def test_load_dict_rejects_non_dict():
    with pytest.raises(turbida.SceneError):
        turbida.load_dict([1, 2, 3])  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["cornell_box", "glass_sphere", "envmap", "mesh"])
def test_canonical_scenes_load_with_defines(scenes_dir, name):
    s = turbida.load_file(scenes_dir / f"{name}.xml", res=8, spp=1)
    img = turbida.render(s, spp=1, seed=0)
    assert img.shape == (8, 8, 3)
    assert np.all(np.isfinite(img))
