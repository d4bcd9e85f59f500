//! Shape tests: hits against values measured with Mitsuba 3.9.1 (`scalar_rgb`,
//! `scene.ray_intersect`), χ² of solid-angle sampling, pdf normalisation, mesh file I/O.

use super::*;
use crate::math::{Transform, Vec2, Vec3};
use crate::sampling::Pcg32;
use crate::sampling::chi2::{Chi2Test, SphericalDomain};
use std::cell::RefCell;
use std::path::PathBuf;

/// χ² histogram resolution (θ × φ), odd as Mitsuba's.
const RES: (usize, usize) = (21, 41);
/// Samples per χ² test.
const N_CHI2: usize = 200_000;
/// χ² significance level.
const ALPHA: f64 = 0.01;
/// Tolerance on the integral of a solid-angle pdf over the sphere (midpoint rule with sharp
/// silhouettes).
const INTEGRAL_TOL: f64 = 0.02;
/// Fixed seed.
const SEED: u64 = 7;
/// Tolerance when comparing with Mitsuba's printed 6-digit values.
const MI_TOL: f32 = 2e-5;

fn close(a: Vec3, b: [f32; 3]) -> bool {
    (a - Vec3::from(b)).abs().max_element() < MI_TOL * (1.0 + a.abs().max_element())
}

fn close2(a: Vec2, b: [f32; 2]) -> bool {
    (a - Vec2::from(b)).abs().max_element() < MI_TOL
}

/// Closest hit over all primitives of one shape (brute force).
fn hit(s: &Shape, o: [f32; 3], d: [f32; 3]) -> Option<SurfaceHit> {
    let ray = Ray::new(Vec3::from(o), Vec3::from(d));
    let mut best: Option<SurfaceHit> = None;
    for i in 0..s.primitive_count() as u32 {
        let t_max = best.map_or(f32::INFINITY, |h| h.t);
        if let Some(h) = s.intersect_primitive(i, &ray, t_max) {
            best = Some(h);
        }
    }
    best
}

/// Assert a hit's t, uv, geometric and shading normal against Mitsuba's.
#[track_caller]
fn check(h: Option<SurfaceHit>, t: f32, uv: [f32; 2], n: [f32; 3], ns: [f32; 3]) {
    let h = h.expect("expected a hit");
    assert!((h.t - t).abs() < MI_TOL * (1.0 + t), "t {} vs {t}", h.t);
    assert!(close2(h.uv, uv), "uv {} vs {uv:?}", h.uv);
    assert!(close(h.ng, n), "ng {} vs {n:?}", h.ng);
    assert!(close(h.ns, ns), "ns {} vs {ns:?}", h.ns);
}

fn sphere(c: [f32; 3], r: f32, t: Transform, flip: bool) -> Shape {
    Shape::Sphere(Sphere::new(Vec3::from(c), r, t, flip).unwrap())
}

#[test]
fn sphere_hits_match_mitsuba() {
    // Values from Mitsuba 3.9.1.
    let s = sphere([0.0; 3], 1.0, Transform::IDENTITY, false);
    let n = [0.3, 0.4, 0.866_025];
    let h = hit(&s, [0.3, 0.4, 5.0], [0.0, 0.0, -1.0]);
    check(h, 4.133_975, [0.147_584, 0.166_667], n, n);
    assert!(close(h.unwrap().dpdu, [-2.513_27, 1.884_96, 0.0]));
    let s = sphere([0.0; 3], 1.0, Transform::IDENTITY, true);
    let n = [0.3, 0.4, -0.866_025];
    check(
        hit(&s, [-0.3, -0.4, 5.0], [0.0, 0.0, -1.0]),
        4.133_975,
        [0.647_584, 0.166_667],
        n,
        n,
    );
    let s = sphere(
        [1.0, 2.0, 3.0],
        2.0,
        Transform::rotate(Vec3::X, 30.0),
        false,
    );
    let n = [0.25, 0.133_975, -0.958_932];
    check(
        hit(&s, [1.5, 0.5, -10.0], [0.0, 0.0, 1.0]),
        11.680_212,
        [0.845_897, 0.854_58],
        n,
        n,
    );
    // From inside the far root is taken; a miss is a miss.
    let s = sphere([0.0; 3], 1.0, Transform::IDENTITY, false);
    assert!((hit(&s, [0.0; 3], [0.0, 0.0, 1.0]).unwrap().t - 1.0).abs() < 1e-6);
    assert!(hit(&s, [0.0, 1.01, 5.0], [0.0, 0.0, -1.0]).is_none());
}

#[test]
fn sphere_rejects_bad_parameters() {
    assert!(
        Sphere::new(Vec3::ZERO, 0.0, Transform::IDENTITY, false)
            .unwrap_err()
            .contains("radius")
    );
    let e = Sphere::new(
        Vec3::ZERO,
        1.0,
        Transform::scale(Vec3::new(1.0, 2.0, 1.0)),
        false,
    );
    assert!(e.unwrap_err().contains("uniform scale"));
    assert!(Sphere::new(Vec3::ZERO, 1.0, Transform::scale(Vec3::splat(3.0)), false).is_ok());
}

#[test]
fn rectangle_and_disk_hits_match_mitsuba() {
    // Values from Mitsuba 3.9.1.
    let z = [0.0, 0.0, 1.0];
    let r = Shape::Rectangle(Rectangle::new(Transform::IDENTITY, false).unwrap());
    let h = hit(&r, [0.3, -0.5, 2.0], [0.0, 0.0, -1.0]);
    check(h, 2.0, [0.65, 0.25], z, z);
    assert!(close(h.unwrap().dpdu, [2.0, 0.0, 0.0]));
    assert!(hit(&r, [1.01, 0.0, 2.0], [0.0, 0.0, -1.0]).is_none());
    let t = Transform::translate(Vec3::X)
        .compose(&Transform::rotate(Vec3::Y, 40.0))
        .compose(&Transform::scale(Vec3::new(2.0, 3.0, 1.0)));
    let r = Shape::Rectangle(Rectangle::new(t, false).unwrap());
    let n = [0.642_788, 0.0, 0.766_044];
    let h = hit(&r, [1.2, 0.5, 5.0], [0.0, 0.0, -1.0]);
    check(h, 5.167_82, [0.565_27, 0.583_333], n, n);
    assert!(close(h.unwrap().dpdu, [3.064_18, 0.0, -2.571_15]));
    assert!((r.area() - 24.0).abs() < 1e-4);

    let d = Shape::Disk(Disk::new(Transform::IDENTITY, false).unwrap());
    let h = hit(&d, [0.3, -0.5, 2.0], [0.0, 0.0, -1.0]);
    check(h, 2.0, [0.583_095, 0.836_011], z, z);
    assert!(close(h.unwrap().dpdu, [0.514_496, -0.857_493, 0.0]));
    check(
        hit(&d, [-0.6, 0.2, -2.0], [0.0, 0.0, 1.0]),
        2.0,
        [0.632_456, 0.448_792],
        z,
        z,
    );
    assert!(hit(&d, [0.8, 0.8, 2.0], [0.0, 0.0, -1.0]).is_none());
    let d = Shape::Disk(Disk::new(Transform::IDENTITY, true).unwrap());
    assert_eq!(
        hit(&d, [0.0, 0.1, 2.0], [0.0, 0.0, -1.0]).unwrap().ng,
        -Vec3::Z
    );
}

#[test]
fn cube_hits_match_mitsuba() {
    // Values from Mitsuba 3.9.1, for Mitsuba's mesh and for our box-tested cube.
    let mesh = Shape::Mesh(TriangleMesh::cube(Transform::IDENTITY, false).unwrap());
    assert_eq!(mesh.primitive_count(), 12);
    let cube = Shape::Cube(Cube::new(Transform::IDENTITY, false).unwrap());
    assert_eq!(cube.primitive_count(), 1);
    for c in [mesh, cube] {
        cube_hits_match_mitsuba_for(&c);
    }
}

fn cube_hits_match_mitsuba_for(c: &Shape) {
    assert!((c.area() - 24.0).abs() < 1e-5);
    let n = [0.0, 0.0, 1.0];
    check(
        hit(c, [0.3, -0.5, 2.0], [0.0, 0.0, -1.0]),
        1.0,
        [0.25, 0.65],
        n,
        n,
    );
    let n = [1.0, 0.0, 0.0];
    check(
        hit(c, [5.0, 0.3, -0.5], [-1.0, 0.0, 0.0]),
        4.0,
        [0.65, 0.75],
        n,
        n,
    );
    let n = [0.0, -1.0, 0.0];
    check(
        hit(c, [0.2, -5.0, 0.6], [0.0, 1.0, 0.0]),
        4.0,
        [0.8, 0.6],
        n,
        n,
    );
}

/// A fresh temporary directory for this test.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("turbida-shape-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &std::path::Path, name: &str, data: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, data).unwrap();
    p
}

fn obj(p: &std::path::Path, flip: bool, face: bool) -> Shape {
    Shape::Mesh(TriangleMesh::load_obj(p, Transform::IDENTITY, flip, face).unwrap())
}

/// Mitsuba's test mesh `participating_media/meshes/background.obj` (Blender export).
const BACKGROUND_OBJ: &str = "v -4.684556 -1.044930 3.122140
v 4.684556 -1.044930 3.122140
v -4.684556 -1.044930 -3.122140
v 4.684556 -1.044930 -3.122140
v -4.684556 4.445930 -3.122140
v 4.684556 4.445930 -3.122140
vt 0.000073 0.999927
vt 0.532096 0.467904
vt 0.532096 0.999927
vt 0.000073 0.467904
vt 0.532096 0.000073
vt 0.000073 0.000073
vn 0.0000 1.0000 0.0000
vn 0.0000 0.0000 1.0000
s off
f 2/1/1 3/2/1 1/3/1
f 4/4/2 5/5/2 3/2/2
f 2/1/1 4/4/1 3/2/1
f 4/4/2 6/6/2 5/5/2
";

#[test]
fn obj_hits_match_mitsuba() {
    // Values from Mitsuba 3.9.1; they pin uv = (u, 1 − v), per-(v/vt/vn) vertices and
    // angle-weighted vertex normals when the file has none.
    let dir = temp_dir("obj");
    let bg = obj(
        &write(&dir, "background.obj", BACKGROUND_OBJ.as_bytes()),
        false,
        false,
    );
    let z = [0.0, 0.0, 1.0];
    let h = hit(&bg, [0.1, 0.2, 5.0], [0.0, 0.0, -1.0]);
    check(h, 8.122_14, [0.260_406, 0.638_166], z, z);
    assert_eq!(h.unwrap().prim, 1);
    let y = [0.0, 1.0, 0.0];
    check(
        hit(&bg, [0.1, 5.0, 0.2], [0.0, -1.0, 0.0]),
        6.044_93,
        [0.260_406, 0.249_044],
        y,
        y,
    );
    check(
        hit(&bg, [0.3, 0.2, 0.1], [0.2, -0.3, -1.0]),
        3.222_14,
        [0.212_455, 0.555_807],
        z,
        z,
    );

    let quad = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
                vn 0 0.6 0.8\nf 1/1/1 2/2/1 3/3/1 4/4/1\n";
    let q = obj(&write(&dir, "quad.obj", quad.as_bytes()), false, false);
    check(
        hit(&q, [0.5, -0.2, 5.0], [0.0, 0.0, -1.0]),
        5.0,
        [0.75, 0.6],
        z,
        [0.0, 0.6, 0.8],
    );
    check(
        hit(&q, [-0.5, 0.2, 5.0], [0.0, 0.0, -1.0]),
        5.0,
        [0.25, 0.4],
        z,
        [0.0, 0.6, 0.8],
    );

    let tet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n";
    let path = write(&dir, "tet.obj", tet.as_bytes());
    let s = 0.577_350_3;
    let t = obj(&path, false, false);
    let h = hit(&t, [0.2, 0.3, 5.0], [0.0, 0.0, -1.0]);
    check(
        h,
        4.5,
        [0.3, 0.5],
        [s, s, s],
        [-0.107_735, 0.249_007, 0.962_491],
    );
    assert!(close(h.unwrap().dpdu, [-1.0, 1.0, 0.0]));
    let ns = [-0.397_664, -0.906_261, -0.143_366];
    check(
        hit(&t, [0.2, -5.0, 0.3], [0.0, 1.0, 0.0]),
        5.0,
        [0.2, 0.3],
        [0.0, -1.0, 0.0],
        ns,
    );
    // face_normals: ns = ng; flip_normals: both flip.
    let t = obj(&path, false, true);
    check(
        hit(&t, [0.2, 0.3, 5.0], [0.0, 0.0, -1.0]),
        4.5,
        [0.3, 0.5],
        [s, s, s],
        [s, s, s],
    );
    let t = obj(&path, true, false);
    let ns = [0.107_735, -0.249_007, -0.962_491];
    check(
        hit(&t, [0.2, 0.3, 5.0], [0.0, 0.0, -1.0]),
        4.5,
        [0.3, 0.5],
        [-s, -s, -s],
        ns,
    );
}

#[test]
fn obj_errors_name_file_and_line() {
    let dir = temp_dir("objerr");
    let missing = dir.join("missing.obj");
    let e = TriangleMesh::load_obj(&missing, Transform::IDENTITY, false, false).unwrap_err();
    assert!(
        e.contains("missing.obj") && e.contains("cannot read"),
        "{e}"
    );
    let p = write(&dir, "short.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
    let e = TriangleMesh::load_obj(&p, Transform::IDENTITY, false, false).unwrap_err();
    assert!(
        e.contains("short.obj:4") && e.contains("malformed face"),
        "{e}"
    );
    let p = write(&dir, "bad.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
    let e = TriangleMesh::load_obj(&p, Transform::IDENTITY, false, false).unwrap_err();
    assert!(
        e.contains("bad.obj:4") && e.contains("malformed face"),
        "{e}"
    );
    let p = write(&dir, "range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 9\n");
    let e = TriangleMesh::load_obj(&p, Transform::IDENTITY, false, false).unwrap_err();
    assert!(
        e.contains("range.obj:5") && e.contains("out of range"),
        "{e}"
    );
    // Negative (relative) indices resolve.
    let p = write(&dir, "neg.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
    assert!(TriangleMesh::load_obj(&p, Transform::IDENTITY, false, false).is_ok());
}

#[test]
fn mesh_constructor_validates() {
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let t = Transform::IDENTITY;
    let e = TriangleMesh::new(p.clone(), None, None, vec![[0, 1, 3]], t, false, false);
    assert!(e.unwrap_err().contains("out of range"));
    let mut bad = p.clone();
    bad[1].x = f32::NAN;
    let e = TriangleMesh::new(bad, None, None, vec![[0, 1, 2]], t, false, false);
    assert!(e.unwrap_err().contains("non-finite"));
    // A degenerate triangle is dropped, the good one kept.
    let p4 = vec![Vec3::ZERO, Vec3::X, Vec3::Y, 2.0 * Vec3::X];
    let m = TriangleMesh::new(p4, None, None, vec![[0, 1, 3], [0, 1, 2]], t, false, false);
    assert_eq!(m.unwrap().triangle_count(), 1);
    let e = TriangleMesh::new(p, None, None, vec![[0, 0, 1]], t, false, false);
    assert!(e.unwrap_err().contains("no non-degenerate"));
}

/// A binary PLY body writer for the round-trip test.
fn ply_bytes(format: &str, big: bool) -> Vec<u8> {
    let verts: [[f32; 5]; 4] = [
        [-1., -1., 0., 0., 0.],
        [1., -1., 0., 1., 0.],
        [1., 1., 0., 1., 1.],
        [-1., 1., 0., 0., 1.],
    ];
    let mut out = format!(
        "ply\nformat {format} 1.0\ncomment round trip\nelement vertex 4\nproperty double x\n\
         property float y\nproperty float z\nproperty ushort junk\nproperty float s\n\
         property float t\nelement face 1\nproperty uchar flags\n\
         property list uchar int vertex_indices\nelement edge 1\nproperty int a\n\
         property int b\nend_header\n"
    )
    .into_bytes();
    let e4 = |v: [u8; 4]| {
        if big {
            v.iter().rev().copied().collect::<Vec<_>>()
        } else {
            v.to_vec()
        }
    };
    if format == "ascii" {
        for v in verts {
            out.extend(format!("{} {} {} 7 {} {}\n", v[0], v[1], v[2], v[3], v[4]).bytes());
        }
        out.extend(b"9 4 0 1 2 3\n3 1\n");
        return out;
    }
    for v in verts {
        let d = f64::from(v[0]).to_le_bytes();
        out.extend(if big {
            d.iter().rev().copied().collect()
        } else {
            d.to_vec()
        });
        out.extend(e4(v[1].to_le_bytes()));
        out.extend(e4(v[2].to_le_bytes()));
        out.extend(if big { [0u8, 7] } else { [7u8, 0] });
        out.extend(e4(v[3].to_le_bytes()));
        out.extend(e4(v[4].to_le_bytes()));
    }
    out.extend([9u8, 4]);
    for i in [0i32, 1, 2, 3] {
        out.extend(e4(i.to_le_bytes()));
    }
    out.extend(e4(3i32.to_le_bytes()));
    out.extend(e4(1i32.to_le_bytes()));
    out
}

#[test]
fn ply_round_trip_ascii_and_binary() {
    // Mitsuba 3.9.1 on the same quad (as two triangles): uv as stored, no v flip.
    let dir = temp_dir("ply");
    for (name, format, big) in [
        ("a.ply", "ascii", false),
        ("le.ply", "binary_little_endian", false),
        ("be.ply", "binary_big_endian", true),
    ] {
        let p = write(&dir, name, &ply_bytes(format, big));
        let m = TriangleMesh::load_ply(&p, Transform::IDENTITY, false, false)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = Shape::Mesh(m);
        assert_eq!(s.primitive_count(), 2, "{name}");
        assert!((s.area() - 4.0).abs() < 1e-6, "{name}");
        let z = [0.0, 0.0, 1.0];
        check(
            hit(&s, [0.5, -0.2, 5.0], [0.0, 0.0, -1.0]),
            5.0,
            [0.75, 0.4],
            z,
            z,
        );
        check(
            hit(&s, [-0.5, 0.2, 5.0], [0.0, 0.0, -1.0]),
            5.0,
            [0.25, 0.6],
            z,
            z,
        );
    }
}

#[test]
fn ply_errors_name_file_and_element() {
    let dir = temp_dir("plyerr");
    let e = TriangleMesh::load_ply(&dir.join("nope.ply"), Transform::IDENTITY, false, false);
    assert!(e.unwrap_err().contains("nope.ply"));
    let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
                end_header\n0 0 0\n1 0 0\n0 1 0\n";
    let p = write(&dir, "range.ply", format!("{head}3 0 1 5\n").as_bytes());
    let e = TriangleMesh::load_ply(&p, Transform::IDENTITY, false, false).unwrap_err();
    assert!(
        e.contains("range.ply") && e.contains("face") && e.contains("out of range"),
        "{e}"
    );
    let p = write(&dir, "short.ply", format!("{head}3 0 1\n").as_bytes());
    let e = TriangleMesh::load_ply(&p, Transform::IDENTITY, false, false).unwrap_err();
    assert!(e.contains("short.ply") && e.contains("'face' #0"), "{e}");
    let p = write(&dir, "junk.ply", format!("{head}3 0 1 q\n").as_bytes());
    let e = TriangleMesh::load_ply(&p, Transform::IDENTITY, false, false).unwrap_err();
    assert!(e.contains("line 13") && e.contains("'q'"), "{e}");
}

/// Sub-cell size of the χ² harness's expected-count integration (8 × 8 per cell).
const D_COS: f64 = 2.0 / (RES.0 * 8) as f64;
/// See [`D_COS`].
const D_PHI: f64 = 2.0 * std::f64::consts::PI / (RES.1 * 8) as f64;
/// Our midpoint rule inside each harness sub-cell (so 64 × 64 per χ² cell).
const FINE: usize = 8;

/// `pdf_solid_angle` at the first hit of the ray from `ref_p` along `w`, 0 on a miss.
fn first_hit_pdf(s: &Shape, ref_p: Vec3, w: Vec3) -> f32 {
    let ray = Ray::new(ref_p, w);
    let mut best: Option<SurfaceHit> = None;
    for i in 0..s.primitive_count() as u32 {
        let t_max = best.map_or(f32::INFINITY, |h| h.t);
        best = s.intersect_primitive(i, &ray, t_max).or(best);
    }
    best.map_or(0.0, |h| s.pdf_solid_angle(ref_p, h.p, h.ng))
}

/// χ² of `sample_solid_angle` directions from `ref_p` against `pdf_solid_angle` evaluated at
/// the first hit along each direction; also checks the pdf integrates to 1 and that each
/// sample's pdf equals `pdf_solid_angle` there.
fn chi2_solid_angle(s: &Shape, ref_p: Vec3, what: &str) {
    let rng = RefCell::new(Pcg32::new(SEED, 3));
    let test = Chi2Test::new(SphericalDomain, RES, N_CHI2, SEED);
    let r = test.run(
        |u| {
            let uc = rng.borrow_mut().uniform();
            let smp = s.sample_solid_angle(ref_p, u, uc)?;
            let pdf = s.pdf_solid_angle(ref_p, smp.p, smp.n);
            assert!(
                (pdf - smp.pdf).abs() <= 1e-3 * smp.pdf,
                "{what}: {pdf} vs {}",
                smp.pdf
            );
            Some((smp.p - ref_p).normalize())
        },
        |w| {
            // The harness integrates the pdf by an 8×8 midpoint rule per cell, too coarse at
            // a shape's silhouette (a sliver cell can get expected 0 but observed > 0), so
            // return the pdf averaged over the harness's sub-cell around `w` instead.
            let cos_t = f64::from(w.z);
            let phi = f64::from(w.y).atan2(f64::from(w.x));
            let mut sum = 0.0;
            for i in 0..FINE {
                for j in 0..FINE {
                    let c = cos_t + D_COS * ((i as f64 + 0.5) / FINE as f64 - 0.5);
                    let ph = phi + D_PHI * ((j as f64 + 0.5) / FINE as f64 - 0.5);
                    let st = (1.0 - c * c).max(0.0).sqrt();
                    let wf = Vec3::new((st * ph.cos()) as f32, (st * ph.sin()) as f32, c as f32);
                    sum += f64::from(first_hit_pdf(s, ref_p, wf));
                }
            }
            (sum / (FINE * FINE) as f64) as f32
        },
    );
    r.assert_pass(ALPHA, what);
    assert!(
        (r.pdf_integral - 1.0).abs() < INTEGRAL_TOL,
        "{what}: ∫pdf = {}",
        r.pdf_integral
    );
}

#[test]
fn chi2_sphere_solid_angle() {
    let s = sphere([0.3, -0.2, 0.5], 1.0, Transform::IDENTITY, false);
    chi2_solid_angle(&s, Vec3::new(0.8, 1.5, -1.4), "sphere (outside)");
    chi2_solid_angle(&s, Vec3::new(0.5, 0.0, 0.6), "sphere (inside)");
}

#[test]
fn chi2_rectangle_solid_angle() {
    let t = Transform::rotate(Vec3::new(1.0, 1.0, 0.0), 30.0)
        .compose(&Transform::scale(Vec3::new(1.5, 0.7, 1.0)));
    let r = Shape::Rectangle(Rectangle::new(t, false).unwrap());
    chi2_solid_angle(&r, Vec3::new(0.3, -0.2, 0.9), "rectangle");
    let d = Shape::Disk(Disk::new(t, true).unwrap());
    chi2_solid_angle(&d, Vec3::new(0.3, -0.2, -0.9), "disk");
}

#[test]
fn chi2_mesh_solid_angle() {
    // A pyramid of unequal faces seen from above its apex: every face is front-facing and every ray hits
    // it at most once, so the first hit's pdf is the whole density.
    let p = vec![
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.3),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 1.0, -0.2),
        Vec3::new(0.6, 0.5, 0.6),
    ];
    let idx = vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
    let m = TriangleMesh::new(p, None, None, idx, Transform::IDENTITY, false, false).unwrap();
    chi2_solid_angle(&Shape::Mesh(m), Vec3::new(0.6, 0.5, 2.0), "mesh");
}

#[test]
fn mesh_area_sampling_is_proportional_to_area() {
    // Two triangles of very different areas: the fraction of samples on the first matches.
    const N: usize = 100_000;
    const TOL: f64 = 0.01; // ≈ 6σ for a binomial with N samples
    let p = vec![
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        Vec3::new(4.0, 0.0, 1.0),
        Vec3::new(4.0, 3.0, 1.0),
    ];
    let m = TriangleMesh::new(
        p,
        None,
        None,
        vec![[0, 1, 2], [3, 4, 1]],
        Transform::IDENTITY,
        false,
        false,
    )
    .unwrap();
    let a0 = 0.5 / f64::from(m.area());
    let s = Shape::Mesh(m);
    let mut rng = Pcg32::new(SEED, 1);
    let mut on0 = 0;
    for _ in 0..N {
        let smp = s.sample_area(rng.uniform2(), rng.uniform());
        assert!((smp.pdf * s.area() - 1.0).abs() < 1e-6);
        if smp.p.z == 0.0 {
            on0 += 1;
        }
    }
    assert!(
        (on0 as f64 / N as f64 - a0).abs() < TOL,
        "{on0} of {N} vs {a0}"
    );
}

#[test]
fn area_samples_lie_on_the_shape_with_pdf_one_over_area() {
    const N: usize = 2000;
    let t =
        Transform::translate(Vec3::new(0.1, 0.2, 0.3)).compose(&Transform::rotate(Vec3::Z, 20.0));
    let shapes = [
        sphere([0.5, 0.0, 0.0], 2.0, t, false),
        Shape::Rectangle(Rectangle::new(t, false).unwrap()),
        Shape::Disk(Disk::new(t, false).unwrap()),
        Shape::Mesh(TriangleMesh::cube(t, false).unwrap()),
        Shape::Cube(Cube::new(t, false).unwrap()),
    ];
    let mut rng = Pcg32::new(SEED, 2);
    for s in &shapes {
        for _ in 0..N {
            let smp = s.sample_area(rng.uniform2(), rng.uniform());
            assert!((smp.pdf * s.area() - 1.0).abs() < 1e-5);
            // Shooting back along −n from just outside hits the sample point with normal n.
            let o = smp.p + 1e-2 * smp.n;
            let h = hit(s, o.into(), (-smp.n).into()).expect("sample not on shape");
            assert!((h.p - smp.p).length() < 1e-3 && h.ng.dot(smp.n) > 0.999);
            assert!(
                (h.uv - smp.uv).abs().max_element() < 2e-3
                    || s.primitive_count() == 1 && h.uv.x.fract() > 0.99
            );
        }
    }
}

#[test]
fn planar_normal_of_flat_shapes_only() {
    let quad = |z1: f32, flip: bool| {
        TriangleMesh::new(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, z1),
            ],
            None,
            None,
            vec![[0, 1, 2], [0, 2, 3]],
            Transform::IDENTITY,
            flip,
            false,
        )
        .unwrap()
    };
    assert_eq!(quad(0.0, false).planar_normal(), Some(Vec3::Z));
    assert_eq!(quad(0.0, true).planar_normal(), Some(-Vec3::Z));
    // A bent quad is not flat.
    assert_eq!(quad(0.3, false).planar_normal(), None);
    let cube = Shape::Mesh(TriangleMesh::cube(Transform::IDENTITY, false).unwrap());
    assert_eq!(cube.planar_normal(), None);
    let r = Shape::Rectangle(Rectangle::new(Transform::IDENTITY, true).unwrap());
    assert_eq!(r.planar_normal(), Some(-Vec3::Z));
    let s = Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0, Transform::IDENTITY, false).unwrap());
    assert_eq!(s.planar_normal(), None);
}

/// [`Shape::point_normal`] gives exactly [`Shape::surface_hit`]'s point and geometric normal,
/// for every shape kind, flipped or not, with and without vertex normals.
#[test]
fn point_normal_equals_the_full_hit() {
    const N_RAYS: usize = 2000;
    let mut rng = Pcg32::new(5, 0);
    let t = Transform::translate(Vec3::new(0.1, -0.2, 0.3));
    let mut shapes = vec![
        sphere([0.0, 0.0, 0.0], 1.0, t, false),
        sphere([0.0, 0.0, 0.0], 1.0, t, true),
        Shape::Rectangle(Rectangle::new(t, false).unwrap()),
        Shape::Disk(Disk::new(t, true).unwrap()),
        Shape::Mesh(TriangleMesh::cube(t, false).unwrap()),
        Shape::Mesh(TriangleMesh::cube(t, true).unwrap()),
        Shape::Cube(Cube::new(t, false).unwrap()),
        Shape::Cube(Cube::new(t, true).unwrap()),
    ];
    // An OBJ with vertex normals (the shading normal differs from ng), and with face normals.
    let dir = temp_dir("point_normal");
    let bg = write(&dir, "background.obj", BACKGROUND_OBJ.as_bytes());
    shapes.push(obj(&bg, false, false));
    shapes.push(obj(&bg, true, true));
    for s in &shapes {
        let mut hits = 0;
        for _ in 0..N_RAYS {
            let o = 6.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 3.0;
            // Aimed into the shape's bounds, so that most rays hit.
            let b = s.bounds();
            let u = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
            let target = b.min + (b.max - b.min) * u;
            let ray = Ray::new(o, (target - o).normalize());
            for i in 0..s.primitive_count() as u32 {
                if let Some(h) = s.intersect_primitive_t(i, &ray, f32::INFINITY) {
                    let full = s.surface_hit(i, &ray, h);
                    assert_eq!(s.point_normal(i, &ray, h), (full.p, full.ng));
                    hits += 1;
                }
            }
        }
        assert!(hits > N_RAYS / 4, "{hits} hits");
    }
}

/// The box-tested [`Cube`] finds the hits of its own 12-triangle mesh: the same t, point,
/// normals, uv, ∂p/∂u and triangle, under rotated, sheared, non-uniformly scaled, mirrored and
/// flipped transforms, from outside and from inside. The two may disagree only on rays that cross
/// within [`EDGE_TOL`] of a face edge, where the triangles' own tests are not watertight.
#[test]
fn cube_matches_its_triangle_mesh() {
    /// Rays per transform.
    const N_RAYS: usize = 20_000;
    /// Object-space distance to a face edge within which hit or miss may differ.
    const EDGE_TOL: f32 = 1e-4;
    /// Relative tolerance on t, p, uv and ∂p/∂u (different f32 operation orders).
    const REL_TOL: f32 = 2e-4;
    let shear = Transform {
        m: crate::math::Mat4::from_cols_array(&[
            1.0, 0.2, 0.0, 0.0, 0.0, 1.0, 0.3, 0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]),
        m_inv: crate::math::Mat4::from_cols_array(&[
            1.0, 0.2, 0.0, 0.0, 0.0, 1.0, 0.3, 0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ])
        .inverse(),
    };
    let transforms = [
        Transform::IDENTITY,
        Transform::translate(Vec3::new(0.3, -0.2, 1.0))
            .compose(&Transform::rotate(
                Vec3::new(1.0, 2.0, 0.5).normalize(),
                33.0,
            ))
            .compose(&Transform::scale(Vec3::new(0.6, 1.7, 0.9))),
        shear.compose(&Transform::scale(Vec3::new(2.0, 0.5, 1.0))),
        // A mirror: the winding normal turns inwards, as the mesh's does.
        Transform::scale(Vec3::new(-1.0, 0.8, 1.2)),
    ];
    let mut rng = Pcg32::new(SEED, 21);
    let (mut hits, mut edge_cases) = (0, 0);
    for t in &transforms {
        for flip in [false, true] {
            let cube = Shape::Cube(Cube::new(*t, flip).unwrap());
            let mesh = Shape::Mesh(TriangleMesh::cube(*t, flip).unwrap());
            let from_world = t.inverse();
            for k in 0..N_RAYS {
                // Half the origins inside the box, half outside.
                let r = if k % 2 == 0 { 0.95 } else { 3.0 };
                let o = t.point(
                    r * (2.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 1.0),
                );
                let target =
                    t.point(2.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 1.0);
                let ray = Ray::new(o, (target - o) * (0.5 + rng.uniform()));
                let t_max = if k % 3 == 0 {
                    1.5 * rng.uniform()
                } else {
                    f32::INFINITY
                };
                let a = cube.intersect_primitive(0, &ray, t_max);
                let b = hit_with(&mesh, &ray, t_max);
                // Distance of a hit from the edges of its face, in object space.
                let edge = |h: &SurfaceHit| {
                    let q = from_world.point(h.p).abs();
                    let mut c = [q.x, q.y, q.z];
                    c.sort_by(f32::total_cmp);
                    1.0 - c[1]
                };
                match (a, b) {
                    (Some(a), Some(b)) => {
                        let near =
                            |x: Vec3, y: Vec3| (x - y).length() <= REL_TOL * (1.0 + y.length());
                        if edge(&b) < EDGE_TOL && (a.t - b.t).abs() > REL_TOL * b.t {
                            edge_cases += 1;
                            continue;
                        }
                        assert!((a.t - b.t).abs() <= REL_TOL * b.t, "t {} vs {}", a.t, b.t);
                        assert!(near(a.p, b.p), "p {} vs {}", a.p, b.p);
                        assert!(near(a.ng, b.ng) && near(a.ns, b.ns), "{a:?} vs {b:?}");
                        assert!(
                            (a.uv - b.uv).abs().max_element() <= REL_TOL,
                            "{a:?} vs {b:?}"
                        );
                        assert!(near(a.dpdu, b.dpdu), "{a:?} vs {b:?}");
                        // The face diagonal belongs to both triangles.
                        let q = from_world.point(b.p);
                        let on_diagonal = {
                            let mut c = [q.x, q.y, q.z];
                            c.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
                            (c[0].abs() - c[1].abs()).abs() < EDGE_TOL
                        };
                        assert!(a.prim == b.prim || on_diagonal, "{a:?} vs {b:?}");
                        hits += 1;
                    }
                    (None, None) => {}
                    (Some(h), None) | (None, Some(h)) => {
                        assert!(edge(&h) < EDGE_TOL, "cube {a:?} vs mesh {b:?} for {ray:?}");
                        edge_cases += 1;
                    }
                }
            }
        }
    }
    assert!(hits > 3 * N_RAYS, "{hits} hits");
    assert!(edge_cases < N_RAYS / 100, "{edge_cases} edge cases");
}

/// The closest hit of `s` along `ray` before `t_max`, over all its primitives.
fn hit_with(s: &Shape, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
    let mut best: Option<SurfaceHit> = None;
    for i in 0..s.primitive_count() as u32 {
        let t = best.map_or(t_max, |h| h.t);
        if let Some(h) = s.intersect_primitive(i, ray, t) {
            best = Some(h);
        }
    }
    best
}
