//! PyO3 glue for the `turbida` Python package: dicts in, numpy arrays out. No rendering logic
//! lives here (polars' `polars-python` split).

use std::path::PathBuf;

use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3, PyReadonlyArray3, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    _native,
    TurbidaError,
    PyException,
    "Base class of every turbida error."
);
create_exception!(
    _native,
    SceneError,
    TurbidaError,
    "A malformed or invalid scene description."
);
create_exception!(
    _native,
    FileError,
    TurbidaError,
    "A file could not be read or written."
);
create_exception!(
    _native,
    OptionsError,
    TurbidaError,
    "Invalid render options."
);

/// Map each core error variant to its own exception class (polars `error.rs`).
fn to_py(e: turbida::Error) -> PyErr {
    let msg = e.to_string();
    match e {
        turbida::Error::Scene { .. } => SceneError::new_err(msg),
        turbida::Error::Io { .. } => FileError::new_err(msg),
        _ => OptionsError::new_err(msg),
    }
}

/// A loaded scene, ready to render.
#[pyclass(module = "turbida._native", frozen)]
struct Scene {
    inner: turbida::scene::Scene,
    desc: Option<String>,
}

#[pymethods]
impl Scene {
    /// Image width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.inner.film.width
    }
    /// Image height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.inner.film.height
    }
    /// Samples per pixel of the scene's sampler.
    #[getter]
    fn spp(&self) -> u32 {
        self.inner.sampler.spp
    }
    /// The scene description as JSON text (None for the built-in scene / XML files).
    fn to_json(&self) -> Option<String> {
        self.desc.clone()
    }
    fn __repr__(&self) -> String {
        turbida::scene::describe(&self.inner)
    }
}

/// Build a scene from JSON text (the Python layer turns dicts into JSON). `arrays` are the
/// grids that `{"array": k}` placeholders in the JSON name (C-contiguous float32, numpy shape
/// (z, y, x) or (z, y, x, c)); they are copied once, without going through JSON.
#[pyfunction]
#[pyo3(signature = (json, base_dir=None, arrays=None))]
fn load_json(
    py: Python<'_>,
    json: &str,
    base_dir: Option<PathBuf>,
    arrays: Option<Vec<PyReadonlyArrayDyn<'_, f32>>>,
) -> PyResult<Scene> {
    let json = json.to_string();
    let arrays: Vec<turbida::scene::GridArray> = arrays
        .unwrap_or_default()
        .iter()
        .map(|a| turbida::scene::GridArray {
            shape: a.shape().to_vec(),
            data: match a.as_slice() {
                Ok(s) => s.to_vec(),
                // Not contiguous: copy in logical (C) order.
                Err(_) => a.as_array().iter().copied().collect(),
            },
        })
        .collect();
    py.detach(move || {
        let desc = turbida::scene::SceneDesc::from_json_str(&json, None)?;
        let inner = turbida::scene::build_with_arrays(&desc, base_dir.as_deref(), None, &arrays)?;
        Ok(Scene {
            inner,
            desc: Some(desc.to_json_string()),
        })
    })
    .map_err(to_py)
}

/// Load a `.json` or Mitsuba `.xml` scene file.
#[pyfunction]
#[pyo3(signature = (path, defines=None))]
fn load_file(
    py: Python<'_>,
    path: PathBuf,
    defines: Option<Vec<(String, String)>>,
) -> PyResult<Scene> {
    let defines = defines.unwrap_or_default();
    py.detach(move || turbida::load_file(&path, &defines).map(|inner| Scene { inner, desc: None }))
        .map_err(to_py)
}

/// The built-in default scene.
#[pyfunction]
fn default_scene(py: Python<'_>) -> PyResult<Scene> {
    py.detach(turbida::default_scene)
        .map(|inner| Scene { inner, desc: None })
        .map_err(to_py)
}

/// Render; returns linear RGB float32 of shape (H, W, 3). The GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (scene, spp=None, seed=None, threads=None))]
fn render<'py>(
    py: Python<'py>,
    scene: &Bound<'py, Scene>,
    spp: Option<u32>,
    seed: Option<u32>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let scene = scene.get();
    let opts = turbida::integrator::RenderOptions {
        spp,
        seed,
        threads,
        time_limit: None,
    };
    let out = py
        .detach(|| {
            turbida::integrator::render(
                &scene.inner,
                &opts,
                &turbida::integrator::Progress::default(),
            )
        })
        .map_err(to_py)?;
    let (w, h) = (out.image.width, out.image.height);
    let flat: Vec<f32> = out.image.data.iter().flatten().copied().collect();
    let arr = Array3::from_shape_vec((h, w, 3), flat)
        .map_err(|e| OptionsError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

/// Write a (H, W, 3) float32 linear RGB array; the extension picks the format.
#[pyfunction]
#[pyo3(signature = (path, array, exposure=0.0))]
fn write_image(path: PathBuf, array: PyReadonlyArray3<'_, f32>, exposure: f32) -> PyResult<()> {
    let a = array.as_array();
    let (h, w, c) = a.dim();
    if c != 3 {
        return Err(OptionsError::new_err(format!(
            "write_image expects an (H, W, 3) array, got (H, W, {c})"
        )));
    }
    let mut img = turbida::io::image::Image::new(w, h);
    for y in 0..h {
        for x in 0..w {
            img.data[y * w + x] = [a[[y, x, 0]], a[[y, x, 1]], a[[y, x, 2]]];
        }
    }
    img.write(&path, exposure).map_err(FileError::new_err)
}

/// Read an image file into a (H, W, 3) float32 linear RGB array.
#[pyfunction]
fn read_image<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let img = turbida::io::image::Image::read(&path).map_err(FileError::new_err)?;
    let flat: Vec<f32> = img.data.iter().flatten().copied().collect();
    let arr = Array3::from_shape_vec((img.height, img.width, 3), flat)
        .map_err(|e| FileError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Scene>()?;
    m.add_function(wrap_pyfunction!(load_json, m)?)?;
    m.add_function(wrap_pyfunction!(load_file, m)?)?;
    m.add_function(wrap_pyfunction!(default_scene, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(write_image, m)?)?;
    m.add_function(wrap_pyfunction!(read_image, m)?)?;
    m.add("TurbidaError", py.get_type::<TurbidaError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("OptionsError", py.get_type::<OptionsError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
