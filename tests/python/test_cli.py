"""The ``turbida`` command line, run as a subprocess.

The binary: ``$TURBIDA_BIN``, else target/release/turbida, else target/debug/turbida, else
``turbida`` on PATH (see conftest.find_turbida_bin)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

TIMEOUT_S = 60
TINY_RES = 8
TINY_SPP = 2

TINY_XML = f"""<scene version="3.0.0">
    <integrator type="path"><integer name="max_depth" value="3"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="{TINY_SPP}"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="{TINY_RES}"/><integer name="height" value="{TINY_RES}"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <shape type="sphere"><float name="radius" value="0.8"/><bsdf type="diffuse"/></shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate x="1" angle="-90"/><translate y="-1"/></transform>
        <bsdf type="diffuse"/>
    </shape>
    <shape type="disk"><transform name="to_world"><translate z="-2"/></transform></shape>
    <emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>
    <emitter type="point"><point name="position" x="1" y="2" z="2"/><rgb name="intensity" value="3"/></emitter>
</scene>
"""
TINY_SHAPES, TINY_EMITTERS = 3, 2

MALFORMED = {
    # An unclosed element: an XML syntax error.
    "syntax": '<scene version="3.0.0"><shape type="sphere"><float name="radius" value="1"/></scene>',
    # Well-formed XML, unknown plugin type.
    "unknown_plugin": '<scene version="3.0.0"><shape type="spherre"/></scene>',
    # Unknown parameter.
    "unknown_param": '<scene version="3.0.0"><shape type="sphere"><float name="radiuss" value="1"/></shape></scene>',
}


def run(bin_: str, *args, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [bin_, *map(str, args)], capture_output=True, text=True, timeout=TIMEOUT_S, cwd=cwd
    )


def test_help_lists_subcommands(turbida_bin):
    r = run(turbida_bin, "--help")
    assert r.returncode == 0, r.stderr
    for word in ("render", "info"):
        assert word in r.stdout, r.stdout


def test_render_help_lists_flags(turbida_bin):
    r = run(turbida_bin, "render", "--help")
    assert r.returncode == 0, r.stderr
    for flag in ("--spp", "--seed", "--threads", "-D", "-o", "--output", "SCENE"):
        assert flag in r.stdout, f"{flag!r} missing from `turbida render --help`:\n{r.stdout}"


def test_version(turbida_bin):
    r = run(turbida_bin, "--version")
    assert r.returncode == 0 and re.search(r"\d+\.\d+", r.stdout), r.stdout + r.stderr


@pytest.mark.parametrize("ext", ["exr", "png", "pfm"])
def test_render_writes_the_file(turbida_bin, tmp_path, ext):
    scene = tmp_path / "tiny.xml"
    scene.write_text(TINY_XML)
    out = tmp_path / f"out.{ext}"
    r = run(turbida_bin, "render", scene, "-o", out, "--spp", TINY_SPP, "--seed", 1, "--threads", 1)
    assert r.returncode == 0, r.stderr
    assert out.is_file() and out.stat().st_size > 0
    import turbida

    img = turbida.read_image(out)
    assert img.shape == (TINY_RES, TINY_RES, 3)
    assert np.all(np.isfinite(img)) and img.max() > 0


def test_render_same_seed_same_file(turbida_bin, tmp_path):
    scene = tmp_path / "tiny.xml"
    scene.write_text(TINY_XML)
    outs = []
    for i, threads in enumerate((1, 2)):
        out = tmp_path / f"out{i}.exr"
        r = run(turbida_bin, "render", scene, "-o", out, "--seed", 5, "--threads", threads)
        assert r.returncode == 0, r.stderr
        outs.append(out)
    import turbida

    np.testing.assert_array_equal(turbida.read_image(outs[0]), turbida.read_image(outs[1]))


def test_render_canonical_scene_with_defines(turbida_bin, scenes_dir, tmp_path):
    out = tmp_path / "cornell.exr"
    r = run(turbida_bin, "render", scenes_dir / "cornell_box.xml", "-o", out, "-D", "res=16", "-D", "spp=2")
    assert r.returncode == 0, r.stderr
    import turbida

    assert turbida.read_image(out).shape == (16, 16, 3)


@pytest.mark.parametrize("kind", sorted(MALFORMED))
def test_malformed_scene_is_a_clean_error(turbida_bin, tmp_path, kind):
    scene = tmp_path / f"bad_{kind}.xml"
    scene.write_text(MALFORMED[kind])
    out = tmp_path / "should_not_exist.exr"
    r = run(turbida_bin, "render", scene, "-o", out)
    assert r.returncode != 0
    err = r.stderr.strip()
    assert err.startswith("error:"), err
    assert "\n\n" not in err, f"stderr is more than one paragraph:\n{err}"
    for bad in ("panicked", "RUST_BACKTRACE", "stack backtrace"):
        assert bad not in r.stderr, r.stderr
    assert not out.exists(), "a failed render must not create the output file"


def test_missing_scene_file_is_a_clean_error(turbida_bin, tmp_path):
    out = tmp_path / "x.exr"
    r = run(turbida_bin, "render", tmp_path / "nope_789.xml", "-o", out)
    assert r.returncode != 0
    assert r.stderr.strip().startswith("error:") and "nope_789.xml" in r.stderr, r.stderr
    assert "panicked" not in r.stderr and not out.exists()


def test_info_prints_the_counts(turbida_bin, tmp_path):
    scene = tmp_path / "tiny.xml"
    scene.write_text(TINY_XML)
    r = run(turbida_bin, "info", scene)
    assert r.returncode == 0, r.stderr
    text = r.stdout

    def count_on_line(word: str, n: int) -> bool:
        return any(
            re.search(word, line, re.I) and re.search(rf"(?<![\d.]){n}(?![\d.])", line)
            for line in text.splitlines()
        )

    assert count_on_line(r"shapes?\b", TINY_SHAPES), f"no line says {TINY_SHAPES} shapes:\n{text}"
    assert count_on_line(r"(emitters?|lights?)\b", TINY_EMITTERS), f"no line says {TINY_EMITTERS} emitters:\n{text}"
